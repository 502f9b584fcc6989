// libFuzzer harness: PLY files through terramap::io::readScan and readScanField.
#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".ply");
  size_t points = 0;
  fuzz::run([&] {
    const Scan scan = io::readScan(path);
    fuzz::expect(!scan.empty(), "readScan returned zero points");
    points = scan.size();
  });
  // One field a run, chosen from the input: present or absent, integer or float.
  static const char* const kFields[] = {"label", "intensity", "x", "classification"};
  const char* field = kFields[fuzz::pick(data, size, 4)];
  fuzz::run(
      [&] {
        const std::vector<uint32_t> values = io::readScanField(path, field);
        fuzz::expect(points == 0 || values.size() == points, "readScanField count differs from readScan's");
      },
      false);
  return 0;
}
