// libFuzzer harness: Redwood / ICL-NUIM `.log` trajectories (a "id id frame" line, then 4 rows of
// the 4x4 pose) through terramap::io::readRedwoodLog.
#include <cmath>

#include "fuzz_util.hpp"
#include "terramap/io/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".log");
  fuzz::run([&] {
    const std::vector<io::StampedPose> poses = io::readRedwoodLog(path);
    fuzz::expect(!poses.empty(), "readRedwoodLog returned no pose");
    for (const io::StampedPose& p : poses) fuzz::expect(std::isfinite(p.stamp), "a pose with a stamp that is not finite");
  });
  return 0;
}
