// libFuzzer harness: KITTI odometry poses.txt (12 numbers a line, row-major 3x4 [R|t]) through
// terramap::viewer::readKittiPoses, as `terramap view` reads trajectories; then
// viewer::classifyInput, which must not call an accepted poses file anything else.
#include "fuzz_util.hpp"
#include "terramap/viewer/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".txt");
  bool accepted = false;
  fuzz::run([&] {
    const std::vector<Eigen::Isometry3d> poses = viewer::readKittiPoses(path);
    fuzz::expect(!poses.empty(), "readKittiPoses returned no pose");
    for (const Eigen::Isometry3d& T : poses) {
      fuzz::expect(T.matrix().allFinite(), "readKittiPoses returned a non-finite pose");
      const Eigen::Matrix3d R = T.linear();
      fuzz::expect((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-3 &&
                       R.determinant() > 0,
                   "readKittiPoses returned a rotation that is not one");
    }
    accepted = true;
  });
  // classifyInput sniffs only the first lines: it may refuse, but never calls a poses file TUM.
  fuzz::run(
      [&] {
        const viewer::InputKind kind = viewer::classifyInput(path);
        fuzz::expect(!accepted || kind == viewer::InputKind::kKittiPoses,
                     "classifyInput does not call an accepted KITTI poses file kKittiPoses");
      },
      false);
  return 0;
}
