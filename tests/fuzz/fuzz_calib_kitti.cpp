// libFuzzer harness: KITTI object calibration .txt through terramap::io::readKittiCalib.
#include "fuzz_util.hpp"
#include "terramap/io/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".txt");
  fuzz::run([&] { io::readKittiCalib(path, 1242, 375); });
  return 0;
}
