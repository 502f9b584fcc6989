// libFuzzer harness: a ROS 2 storage file in sqlite3 (.db3) through terramap::io::openRos2Bag: its
// topics table and the counts of its messages read at open, then every message read in time
// order and one topic alone (fuzz_bag.hpp). SQLite parses the file; what is fuzzed is what the
// reader makes of the tables and rows it is given.
#include "fuzz_bag.hpp"
#include "terramap/io/ros2bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".db3");
  fuzz::run([&] {
    std::unique_ptr<io::Bag> bag = io::openRos2Bag(path);
    fuzz::readWholeBag(*bag);
  });
  return 0;
}
