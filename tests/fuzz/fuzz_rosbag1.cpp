// libFuzzer harness: ROS 1 bags through terramap::io::Ros1Bag: the summary and index read at
// open, then every message read in time order, then one topic alone (fuzz_bag.hpp).
#include "fuzz_bag.hpp"
#include "terramap/io/rosbag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".bag");
  fuzz::run([&] {
    io::Ros1Bag bag(path);
    fuzz::readWholeBag(bag);
  });
  return 0;
}
