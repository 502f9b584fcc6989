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

TEST(TumTrajectory, HostileFilesAreRefused) {
  // Was: "1 0 0 0 0 0 0 0.99" cut from "... 0.9999" read as a changed pose; hex and trailing
  // garbage accepted by operator>>.
  testing::TempDir dir("tum_hostile");
  const std::string good = "# timestamp tx ty tz qx qy qz qw\n1.0 0.5 0 0 0 0 0 1\n2.0 0.25 0 0 0 0 0.0499792 0.9987503\n";
  put(dir / "good.txt", good);
  ASSERT_EQ(io::readTumTrajectory(dir / "good.txt").size(), 2u);
  const std::pair<std::string, const char*> bad[] = {
      {good.substr(0, good.size() - 3), "does not end with a newline"},
      {"1 0 0 0 0 0 0 1", "does not end with a newline"},
      {"1 0x10 0 0 0 0 0 1\n", "line 1: bad number '0x10'"},
      {"1 0 0 0 0 0 0 1\n2 inf 0 0 0 0 0 1\n", "line 2: bad number 'inf'"},
      {"1 1e999 0 0 0 0 0 1\n", "line 1: bad number '1e999'"},
      {"1 0.5abc 0 0 0 0 0 1\n", "line 1: bad number '0.5abc'"},
      {"1 0 0 0 0 0 0 1\n2\t0 0 0 0 0 0 1 junk\n", "line 2: more than 8 values"},
  };
  for (const auto& b : bad) {
    put(dir / "bad.txt", b.first);
    try {
      io::readTumTrajectory(dir / "bad.txt");
      ADD_FAILURE() << "accepted: " << b.first;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(b.second), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(dir / "bad.txt" + ": ", 0), 0u) << e.what();
    }
  }
  // Tabs and CRLF line ends are fine.
  put(dir / "crlf.txt", "1\t0 0 0 0 0 0 1\r\n");
  EXPECT_EQ(io::readTumTrajectory(dir / "crlf.txt").size(), 1u);
}

bool cleanLine(const std::string& m) {
  for (unsigned char c : m)
    if (c < 0x20 || c == 0x7f) return false;
  return !m.empty();
}

TEST(TumTrajectory, ControlBytesInTokensStayOneCleanLine) {
  testing::TempDir dir("tum_ctrl");
  put(dir / "c.txt", "1 0\x01 0 0 0 0 0 1\n");
  try {
    io::readTumTrajectory(dir / "c.txt");
    ADD_FAILURE() << "accepted";
  } catch (const FileError& e) {
    EXPECT_TRUE(cleanLine(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad number '0\\x01'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace terramap
