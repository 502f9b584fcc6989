// libFuzzer harness: TUM RGB-D trajectories through terramap::io::readTumTrajectory.
#include "fuzz_util.hpp"
#include "terramap/io/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".txt");
  fuzz::run([&] {
    const std::vector<io::StampedPose> poses = io::readTumTrajectory(path);
    fuzz::expect(!poses.empty(), "readTumTrajectory returned no pose");
  });
  return 0;
}
