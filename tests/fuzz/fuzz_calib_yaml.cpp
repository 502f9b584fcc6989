// libFuzzer harness: terramap calibration YAML through terramap::io::readCalibrationYaml.
#include "fuzz_util.hpp"
#include "terramap/io/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".yaml");
  fuzz::run([&] {
    const CameraModel cam = io::readCalibrationYaml(path);
    fuzz::expect(cam.width > 0 && cam.height > 0, "calibration with an empty image size");
  });
  return 0;
}
