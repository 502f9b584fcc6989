// terramap traj-eval as a user runs it: TUM and Redwood .log files on either side, the figures
// of known cases, and bad input as a one-line error naming the file with a non-zero exit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli_util.hpp"
#include "terramap/io/trajectory.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::runShell;
using testing::TempDir;

const std::string kExe = TERRAMAP_EXE;

CliRun trajEval(const TempDir& d, const std::string& args) { return runShell(d, "'" + kExe + "' traj-eval " + args); }

void put(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

/// A one-line error on stderr that contains `what`; nothing on stdout.
void expectError(const CliRun& r, const std::string& what, int code = 1) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << "'" << what << "' not in: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("terramap traj-eval: ", 0), 0u) << r.err;
}

/// The number after `key` in `text` (NaN when absent).
double after(const std::string& text, const std::string& key) {
  const size_t p = text.find(key);
  if (p == std::string::npos) return std::nan("");
  return std::stod(text.substr(p + key.size()));
}

/// A 10-pose curved trajectory, stamps 0..9 (frame indices).
std::vector<io::StampedPose> curve(int n = 10) {
  std::vector<io::StampedPose> v(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    v[size_t(k)].stamp = k;
    v[size_t(k)].T_world_cam.linear() = Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
    v[size_t(k)].T_world_cam.translation() = Eigen::Vector3d(0.3 * k, 0.1 * std::sin(double(k)), 0.02 * k * k);
  }
  return v;
}

TEST(CliTrajEval, IclTruthAgainstItselfIsZero) {
  TERRAMAP_REQUIRE_SHARED(log, "icl_livingroom1/rgbd5/trajectory.log");
  TempDir d("cli_traj_icl");
  const CliRun r = trajEval(d, "--est '" + log + "' --ref '" + log + "' --json out.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("5 pairs matched by frame index"), std::string::npos) << r.out;
  EXPECT_NEAR(after(r.out, "ATE rmse "), 0.0, 1e-12) << r.out;
  EXPECT_NEAR(after(r.out, "trans rmse "), 0.0, 1e-12) << r.out;
  EXPECT_GT(after(r.out, "path length "), 0.05) << r.out;  // 5 frames of a hand-held camera
  EXPECT_NE(r.out.find("traj-eval: "), std::string::npos);
  const std::string j = testing::slurp(d / "out.json");
  EXPECT_NE(j.find("\"pairs\": 5"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rmse_m\": 0"), std::string::npos) << j;
}

TEST(CliTrajEval, TumAgainstRedwoodMatchesByFrameIndex) {
  TempDir d("cli_traj_mixed");
  const std::vector<io::StampedPose> ref = curve();
  io::writeRedwoodLog(d / "ref.log", ref);
  // The estimate: the truth in another world frame (ATE 0 after alignment), TUM with frame
  // indices as stamps.
  Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
  G.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  G.translation() = Eigen::Vector3d(1, 2, 3);
  std::vector<io::StampedPose> est = ref;
  for (auto& p : est) p.T_world_cam = G * p.T_world_cam;
  io::writeTumTrajectory(d / "est.txt", est);
  CliRun r = trajEval(d, "--est est.txt --ref ref.log");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(tum, 10 poses)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(redwood, 10 poses): 10 pairs matched by frame index"), std::string::npos) << r.out;
  EXPECT_LT(after(r.out, "ATE rmse "), 1e-4) << r.out;
  EXPECT_LT(after(r.out, "trans rmse "), 1e-4) << r.out;
  // Either side: the same.
  r = trajEval(d, "--est ref.log --ref est.txt");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(after(r.out, "ATE rmse "), 1e-4) << r.out;
  // A TUM file of real timestamps against a .log: matched in pose order; a 2 cm shift of one
  // pose along z gives a known RMSE, below the shift.
  est[4].T_world_cam.translation().z() += 0.02;
  for (size_t k = 0; k < est.size(); ++k) est[k].stamp = 1305031098.0 + 0.033 * double(k);
  io::writeTumTrajectory(d / "est_time.txt", est);
  r = trajEval(d, "--est est_time.txt --ref ref.log --delta 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("estimate in pose order"), std::string::npos) << r.out;
  const double ate = after(r.out, "ATE rmse ");
  EXPECT_GT(ate, 0.004) << r.out;           // 0.02 / sqrt(10) = 0.0063 before the alignment
  EXPECT_LT(ate, 0.02 / std::sqrt(10.0) + 1e-4) << r.out;
  EXPECT_NE(r.out.find("RPE delta 2: 8 pairs"), std::string::npos) << r.out;
  // Both TUM: by nearest stamp within --max-dt (stamps 5 ms apart here).
  std::vector<io::StampedPose> ref_t = est;
  for (auto& p : ref_t) p.stamp += 0.005;
  io::writeTumTrajectory(d / "ref_time.txt", ref_t);
  r = trajEval(d, "--est est_time.txt --ref ref_time.txt");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("10 pairs matched by stamp, max dt 0.02 s"), std::string::npos) << r.out;
  EXPECT_LT(after(r.out, "ATE rmse "), 1e-6) << r.out;
  r = trajEval(d, "--est est_time.txt --ref ref_time.txt --max-dt 0.001");
  expectError(r, "est_time.txt: only 0 of 10 poses match a pose of ref_time.txt (by stamp, max dt 0.001 s)");
  // Both TUM, one of frame indices and one of times: none within the default 0.02 s.
  io::writeTumTrajectory(d / "ref_time.txt", est);
  r = trajEval(d, "--est est.txt --ref ref_time.txt");
  expectError(r, "est.txt: only 0 of 10 poses match a pose of ref_time.txt");
}

TEST(CliTrajEval, BadInputs) {
  TempDir d("cli_traj_bad");
  io::writeRedwoodLog(d / "ok.log", curve());
  // Missing file.
  expectError(trajEval(d, "--est missing.txt --ref ok.log --json out.json"), "missing.txt: ");
  EXPECT_FALSE(fs::exists(d / "out.json"));
  // Malformed lines: TUM and .log.
  put(d / "bad.txt", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n");
  expectError(trajEval(d, "--est bad.txt --ref ok.log --json out.json"), "bad.txt: line 2: expected 'timestamp tx ty tz qx qy qz qw'");
  EXPECT_FALSE(fs::exists(d / "out.json"));
  put(d / "bad.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 1 2\n1 0 0 0\n0 1 x 0\n0 0 1 0\n0 0 0 1\n");
  expectError(trajEval(d, "--est ok.log --ref bad.log"), "bad.log: line 8: bad number 'x'");
  put(d / "cut.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  expectError(trajEval(d, "--est cut.log --ref ok.log"), "cut.log: the file ends inside the pose of frame 0");
  // Too few pairs: 2 poses.
  io::writeRedwoodLog(d / "two.log", curve(2));
  expectError(trajEval(d, "--est two.log --ref ok.log --json out.json"), "two.log: only 2 of 2 poses match a pose of ok.log");
  EXPECT_FALSE(fs::exists(d / "out.json"));
  // Usage errors: exit 2.
  expectError(trajEval(d, "--est ok.log"), "--est and --ref are required", 2);
  expectError(trajEval(d, "--est ok.log --ref ok.log --delta 0"), "--delta", 2);
  expectError(trajEval(d, "--est ok.log --ref ok.log --max-dt -1"), "--max-dt", 2);
  // --json naming an input is refused, the input untouched.
  const std::string before = testing::slurp(d / "ok.log");
  const CliRun r = trajEval(d, "--est ok.log --ref ok.log --json ok.log");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(testing::slurp(d / "ok.log"), before);
  // --help
  const CliRun h = trajEval(d, "--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("frame index"), std::string::npos);
}

}  // namespace
}  // namespace terramap
