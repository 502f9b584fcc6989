// libFuzzer harness: MCAP files through terramap::io::McapBag: the footer, the summary and each
// chunk's message indexes read at open (or the data section scanned when there is no summary),
// then every message read in time order, then one topic alone (fuzz_bag.hpp).
#include "fuzz_bag.hpp"
#include "terramap/io/ros2bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".mcap");
  fuzz::run([&] {
    io::McapBag bag(path);
    fuzz::readWholeBag(bag);
  });
  return 0;
}
