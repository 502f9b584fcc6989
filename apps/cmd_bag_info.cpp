// terramap bag-info BAG: what a ROS 1 bag holds (as `rosbag info`): its duration, chunks and
// compressions, and each topic with its type and message count. Read through io::Ros1Bag, with
// no ROS installation.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/clean_text.hpp"
#include "terramap/io/rosbag.hpp"

namespace terramap::app {

cli::Args bagInfoArgs() {
  cli::Args a("bag-info", "BAG",
              "Prints what a ROS 1 bag (format 2.0, chunks none / bz2 / lz4) holds, as `rosbag info` does: its\n"
              "duration, start and end, messages and chunks by compression, then each topic with its message\n"
              "type and count. The bag is checked as it is read: its index, every chunk info and the index\n"
              "data after each chunk (a truncated bag or a lying length is one line naming it, exit 1).");
  a.positional("BAG", "the .bag file");
  return a;
}

int cmdBagInfo(int argc, char** argv) {
  cli::Args a = bagInfoArgs();
  if (!a.parse(argc, argv)) return 0;
  if (a.positionals().size() != 1) throw cli::UsageError("give one bag");
  const io::Ros1Bag bag(a.positionals()[0]);
  const io::BagSummary& s = bag.summary();
  const auto stamp = [](uint64_t ns) {
    char b[48];
    std::snprintf(b, sizeof b, "%llu.%09llu", static_cast<unsigned long long>(ns / 1000000000ull),
                  static_cast<unsigned long long>(ns % 1000000000ull));
    return std::string(b);
  };
  std::printf("path:        %s\nversion:     2.0\nduration:    %.3f s\n", bag.path().c_str(), s.durationS());
  if (s.messages) std::printf("start:       %s\nend:         %s\n", stamp(s.start_ns).c_str(), stamp(s.end_ns).c_str());
  std::printf("messages:    %zu\nchunks:      %zu (none %zu, bz2 %zu, lz4 %zu)\n", s.messages, s.chunks, s.chunks_none,
              s.chunks_bz2, s.chunks_lz4);
  // One line a topic (its connections summed), in topic order; the type of its first connection.
  std::map<std::string, std::pair<std::string, size_t>> topics;
  size_t width = 0;
  for (const io::BagConnection& c : s.connections) {
    const std::string topic = cleanText(c.topic);  // one line a topic whatever the bag holds
    auto& t = topics[topic];
    if (t.first.empty()) t.first = cleanText(c.type);
    t.second += c.messages;
    width = std::max(width, topic.size());
  }
  std::printf("topics:\n");
  for (const auto& [topic, t] : topics)
    std::printf("  %-*s %8zu msgs : %s\n", int(width), topic.c_str(), t.second, t.first.c_str());
  return 0;
}

}  // namespace terramap::app
