// libFuzzer harness: SemanticKITTI .label files through terramap::io::readLabelFile.
#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".label");
  fuzz::run([&] {
    const std::vector<uint32_t> labels = io::readLabelFile(path);
    fuzz::expect(labels.size() * 4 == size, "label count is not size / 4");
  });
  // With an expected count (the scan's point count): the input's own count or a wrong one.
  const size_t expected = fuzz::pick(data, size, 2) == 0 ? size / 4 : size / 4 + 1;
  fuzz::run(
      [&] {
        const std::vector<uint32_t> labels = io::readLabelFile(path, expected);
        fuzz::expect(expected == 0 || labels.size() == expected, "label count differs from expected_count");
      },
      false);
  return 0;
}
