// libFuzzer harness: KITTI .bin scans through terramap::io::readScan.
#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".bin");
  fuzz::run([&] {
    const Scan scan = io::readScan(path);
    fuzz::expect(!scan.empty(), "readScan returned zero points");
    fuzz::expect(scan.size() * sizeof(Point) == size, ".bin point count is not size / 16");
  });
  return 0;
}
