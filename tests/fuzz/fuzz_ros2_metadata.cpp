// libFuzzer harness: a ROS 2 bag folder's metadata.yaml through terramap::io::openRos2Bag. The
// input is the folder's metadata.yaml; beside it lies bag_0.mcap, an MCAP file without messages
// (header, data end, footer), so that a metadata.yaml naming it opens; then every message is read
// (fuzz_bag.hpp).
#include <filesystem>
#include <fstream>

#include "fuzz_bag.hpp"
#include "terramap/io/ros2bag.hpp"

namespace {

/// An MCAP file holding no message: magic, Header (empty profile and library), DataEnd, Footer
/// (no summary), magic.
std::string emptyMcap() {
  const std::string magic("\x89MCAP0\r\n", 8);
  const auto u64 = [](uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
  const auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  return magic + std::string(1, '\x01') + u64(8) + u32(0) + u32(0) + std::string(1, '\x0f') + u64(4) + u32(0) +
         std::string(1, '\x02') + u64(20) + u64(0) + u64(0) + u32(0) + magic;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string dir = fuzz::workDir() + "/bag";
  static const bool made = [&] {
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/bag_0.mcap", std::ios::binary) << emptyMcap();
    return true;
  }();
  (void)made;
  std::ofstream(dir + "/metadata.yaml", std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  fuzz::run([&] {
    std::unique_ptr<io::Bag> bag = io::openRos2Bag(dir);
    fuzz::readWholeBag(*bag);
  });
  return 0;
}
