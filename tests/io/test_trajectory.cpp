// TUM trajectory files: round trip and every malformed line as a FileError with its line.
#include "terramap/io/trajectory.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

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

namespace terramap {
namespace {

std::vector<io::StampedPose> redwoodPoses() {
  std::vector<io::StampedPose> poses(4);
  for (int k = 0; k < 4; ++k) {
    poses[size_t(k)].stamp = 2 * k;  // frame ids need not be consecutive
    poses[size_t(k)].T_world_cam.linear() =
        Eigen::AngleAxisd(0.4 * k - 0.3, Eigen::Vector3d(-1, 2, 0.5).normalized()).toRotationMatrix();
    poses[size_t(k)].T_world_cam.translation() = Eigen::Vector3d(0.1 * k, 1.0 / 3.0, -2.5 * k);
  }
  return poses;
}

TEST(RedwoodLog, RoundTripFormatDetectionAndErrors) {
  testing::TempDir dir("redwood_log");
  const std::vector<io::StampedPose> poses = redwoodPoses();
  io::writeRedwoodLog(dir / "t.log", poses);
  const std::string text = [&] {
    std::ifstream f(dir / "t.log");
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }();
  EXPECT_EQ(text.rfind("0 0 1\n", 0), 0u) << text;
  EXPECT_NE(text.find("\n6 6 7\n"), std::string::npos) << text;
  const auto back = io::readRedwoodLog(dir / "t.log");
  ASSERT_EQ(back.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(back[k].stamp, poses[k].stamp);
    EXPECT_TRUE(back[k].T_world_cam.isApprox(poses[k].T_world_cam, 1e-14));
  }
  // Format by extension, else by content; readTrajectory follows it.
  EXPECT_EQ(io::trajectoryFormat(dir / "t.log"), io::TrajectoryFormat::kRedwood);
  put(dir / "noext", text);
  EXPECT_EQ(io::trajectoryFormat(dir / "noext"), io::TrajectoryFormat::kRedwood);
  EXPECT_EQ(io::readTrajectory(dir / "noext").size(), 4u);
  io::writeTumTrajectory(dir / "t.txt", poses);
  EXPECT_EQ(io::trajectoryFormat(dir / "t.txt"), io::TrajectoryFormat::kTum);
  EXPECT_STREQ(io::toString(io::trajectoryFormat(dir / "t.txt")), "tum");
  const auto tum = io::readTrajectory(dir / "t.txt");
  ASSERT_EQ(tum.size(), 4u);
  EXPECT_TRUE(tum[3].T_world_cam.isApprox(poses[3].T_world_cam, 1e-7));
  // Tabs, several blanks, CRLF and blank lines are fine (Open3D's odometry.log style).
  put(dir / "tabs.log", "0\t0\t1\r\n   1    0    0    2\n   0    1    0    2\r\n\n   0    0    1 -0.3\n   0    0    0    1\n");
  const auto tabs = io::readRedwoodLog(dir / "tabs.log");
  ASSERT_EQ(tabs.size(), 1u);
  EXPECT_EQ(tabs[0].T_world_cam.translation(), Eigen::Vector3d(2, 2, -0.3));
  // Stamps that are not frame indices cannot be written as a .log.
  std::vector<io::StampedPose> timed = poses;
  timed[1].stamp = 1.5;
  EXPECT_THROW(io::writeRedwoodLog(dir / "x.log", timed), FileError);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.log"));

  const std::string I = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  const std::pair<std::string, const char*> bad[] = {
      {"0 0\n" + I, "line 1: expected a header 'i j k'"},
      {"0 0 x\n" + I, "line 1: bad frame id 'x'"},
      {"-1 0 1\n" + I, "line 1: bad frame id '-1'"},
      {"0 0 1\n1 0 0 0\n0 1 0\n", "line 3: expected 4 numbers"},
      {"0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0x1\n0 0 0 1\n", "line 4: bad number '0x1'"},
      {"0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n", "pose of frame 0: the last matrix row is not 0 0 0 1"},
      {"0 0 1\n2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "pose of frame 0: the 3x3 block is not a rotation"},
      {"0 0 1\n-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "not a rotation"},  // a reflection
      {"3 3 4\n" + I + "3 3 4\n" + I, "line 6: frame ids must increase (3 after 3)"},
      {"0 0 1\n" + I + "1 1 2\n1 0 0 0\n", "the file ends inside the pose of frame 1 (line 6"},
      {"\n\n", "no pose"},
  };
  for (const auto& b : bad) {
    put(dir / "bad.log", b.first);
    try {
      io::readRedwoodLog(dir / "bad.log");
      ADD_FAILURE() << "accepted: " << b.first;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(b.second), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(dir / "bad.log" + ": ", 0), 0u) << e.what();
      EXPECT_TRUE(cleanLine(e.what())) << e.what();
    }
  }
  EXPECT_THROW(io::readTrajectory(dir / "missing.log"), FileError);
}

TEST(RedwoodLog, IclTruth) {
  TERRAMAP_REQUIRE_SHARED(log, "icl_livingroom1/rgbd5/trajectory.log");
  const auto poses = io::readTrajectory(log);
  ASSERT_EQ(poses.size(), 5u);
  for (size_t k = 0; k < 5; ++k) EXPECT_EQ(poses[k].stamp, double(k));
  // The first pose of the file, camera-to-world.
  EXPECT_NEAR(poses[0].T_world_cam(0, 0), -0.2739592186924325, 1e-12);
  EXPECT_NEAR(poses[0].T_world_cam(2, 3), 2.1264800183565487, 1e-12);
  EXPECT_NEAR(poses[0].T_world_cam.linear().determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace terramap
