#include "terramap/io/bag.hpp"

#include <set>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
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
  for (const std::string& x : types)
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
  throw FileError(path, "not a bag (a ROS 1 .bag starts with '#ROSBAG V2.0')");
}

bool isBag(const std::string& path) { return isRos1Bag(path); }

}  // namespace terramap::io
