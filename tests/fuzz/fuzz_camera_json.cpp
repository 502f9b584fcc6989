// libFuzzer harness: Open3D camera.json (PinholeCameraIntrinsic) through terramap::io::parseIntrinsics,
// the reader rgbd-map uses for a sequence's camera.json and for --intrinsics FILE.
#include "fuzz_util.hpp"
#include "terramap/io/rgbd_sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".json", "camera");
  fuzz::run([&] {
    const PinholeIntrinsics k = io::parseIntrinsics(path);
    fuzz::expect(k.width > 0 && k.height > 0, "intrinsics with an empty image size");
    fuzz::expect(k.fx > 0 && k.fy > 0, "intrinsics with a focal length <= 0");
  });
  return 0;
}
