// terramap bag-info BAG: what a bag holds (as `rosbag info` / `ros2 bag info`): its format,
// duration, chunks and compressions, each topic with its type, message count and the commands
// that read it, then ready-to-run command lines for the topics it found. Read through io::Bag,
// with no ROS installation.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/clean_text.hpp"
#include "terramap/io/bag.hpp"

namespace terramap::app {

namespace {

/// The options of terramap's commands that read a topic of `type` ("" when none does: skipped).
std::string readersOf(const std::string& type, bool depth_like) {
  if (type == "sensor_msgs/PointCloud2") return "ground --topic, online --scan-topic";
  if (type == "sensor_msgs/Image" || type == "sensor_msgs/CompressedImage")
    return depth_like ? "rgbd-map --depth-topic" : "online --image-topic, observe --image-topic, rgbd-map --color-topic";
  if (type == "sensor_msgs/CameraInfo") return "online / rgbd-map --camera-info-topic";
  if (type == "tf2_msgs/TFMessage" || type == "tf/tfMessage") return "online --tf-topic (the LIDAR-to-camera pose)";
  return "";
}

bool depthLike(const std::string& topic) { return topic.find("depth") != std::string::npos; }

std::string shellQuoted(const std::string& s) {
  return s.find_first_of(" '\"\\$`") == std::string::npos ? s : "'" + s + "'";
}

}  // namespace

cli::Args bagInfoArgs() {
  cli::Args a("bag-info", "BAG",
              "Prints what a bag holds, as `rosbag info` / `ros2 bag info` do: its format (ROS 1 bag 2.0 with\n"
              "chunks none / bz2 / lz4; ROS 2 bag folder with sqlite3 .db3 or .mcap storage; .mcap with chunks\n"
              "none / zstd / lz4), duration, start and end, messages and chunks by compression, then each\n"
              "topic with its message type, count and the commands that read it (other types are skipped by\n"
              "every command), and command lines for the topics found. The bag is checked as it is read: a\n"
              "truncated bag or a lying length is one line naming it, exit 1.");
  a.positional("BAG", "a .bag or .mcap file, or a ROS 2 bag folder");
  return a;
}

int cmdBagInfo(int argc, char** argv) {
  cli::Args a = bagInfoArgs();
  if (!a.parse(argc, argv)) return 0;
  if (a.positionals().size() != 1) throw cli::UsageError("give one bag");
  const std::unique_ptr<io::Bag> bag = io::openBag(a.positionals()[0]);
  const io::BagSummary& s = bag->summary();
  const auto stamp = [](uint64_t ns) {
    char b[48];
    std::snprintf(b, sizeof b, "%llu.%09llu", static_cast<unsigned long long>(ns / 1000000000ull),
                  static_cast<unsigned long long>(ns % 1000000000ull));
    return std::string(b);
  };
  std::printf("path:        %s\nformat:      %s\nduration:    %.3f s\n", bag->path().c_str(), s.format.c_str(), s.durationS());
  if (s.messages) std::printf("start:       %s\nend:         %s\n", stamp(s.start_ns).c_str(), stamp(s.end_ns).c_str());
  std::printf("messages:    %zu\n", s.messages);
  if (s.chunks) {
    std::string by;
    for (const auto& [name, n] : std::vector<std::pair<const char*, size_t>>{
             {"none", s.chunks_none}, {"bz2", s.chunks_bz2}, {"lz4", s.chunks_lz4}, {"zstd", s.chunks_zstd}})
      if (n) by += std::string(by.empty() ? "" : ", ") + name + " " + std::to_string(n);
    std::printf("chunks:      %zu (%s)\n", s.chunks, by.c_str());
  }
  // One line a topic (its connections summed), in topic order; the type of its first connection.
  struct Topic {
    std::string type;
    size_t messages = 0;
  };
  std::map<std::string, Topic> topics;
  size_t width = 0, twidth = 0;
  for (const io::BagConnection& c : s.connections) {
    const std::string topic = cleanText(c.topic);  // one line a topic whatever the bag holds
    Topic& t = topics[topic];
    if (t.type.empty()) t.type = cleanText(c.type);
    t.messages += c.messages;
    width = std::max(width, topic.size());
  }
  for (const auto& [topic, t] : topics) twidth = std::max(twidth, t.type.size());
  std::printf("topics:\n");
  std::vector<std::string> clouds, colour, depth, info, tf;
  for (const auto& [topic, t] : topics) {
    const std::string r = readersOf(t.type, depthLike(topic));
    std::printf("  %-*s %8zu msgs : %-*s  %s\n", int(width), topic.c_str(), t.messages, int(twidth), t.type.c_str(),
                r.empty() ? "(skipped: no command reads it)" : r.c_str());
    if (t.messages == 0) continue;
    if (t.type == "sensor_msgs/PointCloud2") clouds.push_back(topic);
    else if (t.type == "sensor_msgs/CameraInfo") info.push_back(topic);
    else if (t.type == "tf2_msgs/TFMessage" || t.type == "tf/tfMessage") tf.push_back(topic);
    else if (!r.empty()) (depthLike(topic) ? depth : colour).push_back(topic);
  }
  const std::string b = shellQuoted(bag->path());
  std::vector<std::string> lines;
  for (const std::string& c : clouds)
    lines.push_back("terramap ground " + b + " --topic " + shellQuoted(c) + " --output 'labels/{index}.label'");
  const std::string ci = info.empty() ? "" : " --camera-info-topic " + shellQuoted(info[0]);
  // online: the calibration from the bag when it has a camera info and transforms, else a file.
  const std::string calib = !info.empty() && !tf.empty()
                                ? ci + (tf[0] == "/tf_static" ? std::string() : " --tf-topic " + shellQuoted(tf[0]))
                                : std::string(" --calib CALIB");
  if (!colour.empty() && !clouds.empty())
    lines.push_back("terramap online --bag " + b + " --image-topic " + shellQuoted(colour[0]) + " --scan-topic " +
                    shellQuoted(clouds[0]) + calib + " --output-dir online_out");
  if (!colour.empty() && !depth.empty())
    lines.push_back("terramap rgbd-map --bag " + b + " --color-topic " + shellQuoted(colour[0]) + " --depth-topic " +
                    shellQuoted(depth[0]) + ci + " --output-dir rgbd_out");
  if (!colour.empty())
    lines.push_back("terramap observe --bag " + b + " --image-topic " + shellQuoted(colour[0]) + " --output-dir observe_out");
  if (!lines.empty()) {
    std::printf("commands:\n");
    for (const std::string& l : lines) std::printf("  %s\n", l.c_str());
  }
  return 0;
}

}  // namespace terramap::app
