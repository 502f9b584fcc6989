#include "terramap/io/bag.hpp"

#include <filesystem>
#include <set>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/ros2bag.hpp"
#include "terramap/io/rosbag.hpp"

namespace terramap::io {

size_t Bag::messageCount(const std::string& topic) const {
  size_t n = 0;
  for (const BagConnection& c : summary().connections)
    if (c.topic == topic) n += c.messages;
  return n;
}

std::string Bag::topicType(const std::string& topic) const {
  for (const BagConnection& c : summary().connections)
    if (c.topic == topic) return c.type;
  return "";
}

size_t Bag::skip(size_t n) {
  BagMessage m;
  size_t k = 0;
  while (k < n && next(m)) ++k;
  return k;
}

std::string requireTopic(const Bag& bag, const std::string& topic, const std::vector<std::string>& types,
                         const std::string& flag) {
  const std::string t = bag.topicType(topic);
  if (t.empty()) {
    std::set<std::string> names;
    for (const BagConnection& c : bag.summary().connections) names.insert(cleanText(c.topic));
    std::string have;
    for (const std::string& n : names) have += " " + n;
    throw FileError(bag.path(), "no topic '" + cleanText(topic) + "' (" + flag + ") in the bag; its topics:" +
                                    (have.empty() ? std::string(" none") : have));
  }
  for (const std::string& x : types.empty() ? std::vector<std::string>{t} : types)
    if (t == x) {
      if (bag.messageCount(topic) == 0) throw FileError(bag.path(), "topic " + cleanText(topic) + " (" + flag + ") has no message");
      return t;
    }
  std::string want;
  for (const std::string& x : types) want += (want.empty() ? "" : " or ") + x;
  throw FileError(bag.path(), "topic " + cleanText(topic) + " (" + flag + ") is " + cleanText(t) + ", not " + want);
}

std::string rosTypeName(const std::string& type) {
  const size_t a = type.find('/');
  if (a == std::string::npos) return type;
  const size_t b = type.find('/', a + 1);
  if (b == std::string::npos || type.compare(a + 1, b - a - 1, "msg") != 0) return type;
  return type.substr(0, a) + type.substr(b);
}

std::unique_ptr<Bag> openBag(const std::string& path) {
  if (isRos1Bag(path)) return std::make_unique<Ros1Bag>(path);
  if (isMcap(path)) return openMcap(path);
  std::error_code ec;
  if (isRos2BagFolder(path) || isSqliteFile(path) || std::filesystem::path(path).filename() == "metadata.yaml")
    return openRos2Bag(path);
  if (std::filesystem::is_directory(path, ec))
    throw FileError(path, "not a bag: a folder without metadata.yaml (a ROS 2 bag folder holds one)");
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "no such file or folder");
  throw FileError(path, "not a bag (a ROS 1 .bag starts with '#ROSBAG V2.0', an .mcap with its magic, a .db3 is an "
                        "SQLite database, a ROS 2 bag is a folder with metadata.yaml)");
}

bool isBag(const std::string& path) {
  return isRos1Bag(path) || isMcap(path) || isRos2BagFolder(path) || isSqliteFile(path);
}

}  // namespace terramap::io
