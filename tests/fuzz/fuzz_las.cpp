// libFuzzer harness: LAS files through terramap::io::readScan and readScanField, and the
// classification rewrite (io::writeLasClassified) of every accepted input (fuzz_las.hpp).
#include "fuzz_las.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return terramap::fuzz::lasLikeInput(data, size, ".las");
}
