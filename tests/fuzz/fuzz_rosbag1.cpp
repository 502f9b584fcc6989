// libFuzzer harness: ROS 1 bags through terramap::io::Ros1Bag: the summary and index read at
// open, then every message read in time order, then one topic alone.
#include "fuzz_util.hpp"
#include "terramap/io/rosbag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".bag");
  fuzz::run([&] {
    io::Ros1Bag bag(path);
    io::BagMessage m;
    size_t n = 0;
    while (bag.next(m)) ++n;
    fuzz::expect(n == bag.summary().messages, "fewer messages read than the index holds");
    if (!bag.summary().connections.empty()) {
      const std::string topic = bag.summary().connections[0].topic;
      bag.select({topic});
      size_t k = 0;
      while (bag.next(m)) fuzz::expect(m.topic == topic && m.index == k++, "a message of another topic or rank");
      fuzz::expect(k == bag.messageCount(topic), "the topic's count differs from its messages");
    }
  });
  return 0;
}
