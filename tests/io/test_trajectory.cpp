// TUM trajectory files: round trip and every malformed line as a FileError with its line.
#include "terramap/io/trajectory.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

void put(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

TEST(TumTrajectory, RoundTripAndErrors) {
  testing::TempDir dir("tum");
  std::vector<io::StampedPose> poses(3);
  for (int k = 0; k < 3; ++k) {
    poses[size_t(k)].stamp = 10.0 + 0.5 * k;
    poses[size_t(k)].T_world_cam.linear() =
        Eigen::AngleAxisd(0.3 * k + 0.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    poses[size_t(k)].T_world_cam.translation() = Eigen::Vector3d(k, -2.0 * k, 0.5);
  }
  io::writeTumTrajectory(dir / "gt.txt", poses);
  const auto back = io::readTumTrajectory(dir / "gt.txt");
  ASSERT_EQ(back.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(back[k].stamp, poses[k].stamp, 1e-6);
    EXPECT_TRUE(back[k].T_world_cam.isApprox(poses[k].T_world_cam, 1e-7));
  }
  // The TUM benchmark's own header and spacing.
  put(dir / "tum.txt", "# ground truth trajectory\n# file: 'x.bag'\n# timestamp tx ty tz qx qy qz qw\n"
                       "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n");
  EXPECT_EQ(io::readTumTrajectory(dir / "tum.txt").size(), 1u);
  const std::pair<const char*, const char*> bad[] = {
      {"1 2 3\n", "line 1"},
      {"1 0 0 0 0 0 0 1 9\n", "more than 8"},
      {"1 0 0 0 0 0 0 2\n", "quaternion"},
      {"2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "increase"},
      {"# only a comment\n", "no pose"},
      {"1 nan 0 0 0 0 0 1\n", "line 1"},
  };
  for (const auto& b : bad) {
    put(dir / "bad.txt", b.first);
    try {
      io::readTumTrajectory(dir / "bad.txt");
      ADD_FAILURE() << "accepted: " << b.first;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(b.second), std::string::npos) << e.what();
      EXPECT_EQ(e.path(), dir / "bad.txt");
    }
  }
  EXPECT_THROW(io::readTumTrajectory(dir / "missing.txt"), FileError);
}

}  // namespace
}  // namespace terramap
