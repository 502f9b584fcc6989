// terramap traj-eval: absolute trajectory error (Horn / Umeyama alignment) and relative pose
// error of an estimated trajectory against a reference (TUM RGB-D benchmark, Sturm et al. 2012).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/geometry/trajectory_metrics.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/trajectory.hpp"

namespace terramap::app {

namespace {

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

/// A JSON number: JSON has no inf / nan (they would make the file unreadable), null instead.
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

/// Frame indices as stamps, for matching against a Redwood .log: a TUM file's own stamps when
/// every one is a whole number >= 0 (a trajectory written with frame indices, as rgbd-map does
/// for a sequence without timestamps), else its pose order 0, 1, 2, ...
bool toFrameIndices(std::vector<io::StampedPose>& poses) {
  bool whole = true;
  for (const auto& p : poses) whole = whole && p.stamp >= 0 && p.stamp == std::floor(p.stamp);
  if (whole) return false;
  for (size_t k = 0; k < poses.size(); ++k) poses[k].stamp = double(k);
  return true;
}

}  // namespace

cli::Args trajEvalArgs() {
  cli::Args a("traj-eval", "--est E --ref R [--max-dt S] [--delta N] [--json F]",
              "Scores an estimated camera trajectory against a reference, as the TUM RGB-D benchmark:\n"
              "ATE (absolute trajectory error: RMSE, mean, median, max of the position errors after the\n"
              "least-squares rigid alignment of the estimate onto the reference, Horn 1987 / Umeyama 1991,\n"
              "no scale) and RPE (relative pose error over poses --delta apart: E_i = (Q_i^-1 Q_i+d)^-1\n"
              "(P_i^-1 P_i+d), translational RMSE in m and rotational RMSE in degrees), plus the path\n"
              "length of the estimate over the matched poses.\n"
              "Files: TUM ('timestamp tx ty tz qx qy qz qw', camera-to-world) or Redwood / Open3D .log\n"
              "('i j k' then the 4x4 camera-to-world matrix; the stamp is the frame index i), by the .log\n"
              "extension or the content. Matching: by nearest stamp within --max-dt, each pose used once.\n"
              "When either file is a Redwood .log the poses are matched by frame index: the .log's frame\n"
              "ids, and for a TUM file its stamps when all are whole numbers (frame indices, as rgbd-map\n"
              "writes for a sequence without timestamps), else its pose order 0, 1, 2, ...\n"
              "At least 3 matched poses are needed.");
  a.option("est", "E", "estimated trajectory (TUM or .log)");
  a.option("ref", "R", "reference (truth) trajectory (TUM or .log)");
  addSettingOptions(a, TrajectoryMatchParams::settings(), TrajectoryMatchParams{});
  a.option("delta", "N", "RPE: compare motions over N matched poses, >= 1", "1");
  a.option("json", "F", "also write the figures to this JSON file");
  return a;
}

int cmdTrajEval(int argc, char** argv) {
  cli::Args a = trajEvalArgs();
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("est") || !a.has("ref")) throw cli::UsageError("--est and --ref are required");
  TrajectoryMatchParams mp;
  applySettingFlags(a, TrajectoryMatchParams::settings(), mp);
  const int delta = a.integer("delta");
  if (delta < 1) throw cli::UsageError("--delta must be >= 1, got " + std::to_string(delta));
  const std::string est_path = a.str("est"), ref_path = a.str("ref");
  Timer total, t;
  io::OutputSet outs;
  if (a.has("json")) {
    outs.protect(est_path);
    outs.protect(ref_path);
    outs.stage(a.str("json"));
  }
  const io::TrajectoryFormat est_fmt = io::trajectoryFormat(est_path), ref_fmt = io::trajectoryFormat(ref_path);
  std::vector<io::StampedPose> est = io::readTrajectory(est_path), ref = io::readTrajectory(ref_path);
  const double read_ms = t.lap();
  const bool by_index = est_fmt == io::TrajectoryFormat::kRedwood || ref_fmt == io::TrajectoryFormat::kRedwood;
  std::string match = "by stamp, max dt " + num(mp.max_dt) + " s";
  if (by_index) {
    const bool est_order = est_fmt == io::TrajectoryFormat::kTum && toFrameIndices(est);
    const bool ref_order = ref_fmt == io::TrajectoryFormat::kTum && toFrameIndices(ref);
    match = "by frame index";
    if (est_order || ref_order) match += std::string(" (") + (est_order ? "estimate" : "reference") +
                                         (est_order && ref_order ? " and reference" : "") + " in pose order)";
    mp.max_dt = 0;  // whole numbers: exact
  }
  const std::vector<std::pair<int, int>> pairs = matchByStamp(est, ref, mp);
  if (pairs.size() < 3)
    throw FileError(est_path, "only " + std::to_string(pairs.size()) + " of " + std::to_string(est.size()) +
                                  " poses match a pose of " + ref_path + " (" + match + "); at least 3 are needed");
  const AteResult ate = computeAte(est, ref, pairs);
  const RpeResult rpe = computeRpe(est, ref, pairs, delta);
  // The readers bound positions (io::kMaxTrajectoryCoordinate), so the figures are finite.
  if (!std::isfinite(ate.rmse_m) || !std::isfinite(ate.path_length_m) || !std::isfinite(rpe.trans_rmse_m))
    throw FileError(est_path, "the trajectory errors against " + ref_path + " are not finite numbers");
  const double eval_ms = t.lap();
  if (a.has("json")) {
    std::string j = "{\n";
    j += "  \"command\": \"traj-eval\",\n";
    j += "  \"est\": " + jsonString(est_path) + ", \"est_format\": \"" + io::toString(est_fmt) + "\", \"est_poses\": " +
         std::to_string(est.size()) + ",\n";
    j += "  \"ref\": " + jsonString(ref_path) + ", \"ref_format\": \"" + io::toString(ref_fmt) + "\", \"ref_poses\": " +
         std::to_string(ref.size()) + ",\n";
    j += "  \"matching\": " + jsonString(match) + ", \"pairs\": " + std::to_string(ate.pairs) + ",\n";
    j += "  \"ate\": {\"rmse_m\": " + num(ate.rmse_m) + ", \"mean_m\": " + num(ate.mean_m) + ", \"median_m\": " +
         num(ate.median_m) + ", \"max_m\": " + num(ate.max_m) + "},\n";
    j += "  \"path_length_m\": " + num(ate.path_length_m) + ",\n";
    j += "  \"rpe\": {\"delta\": " + std::to_string(delta) + ", \"pairs\": " + std::to_string(rpe.pairs) +
         ", \"trans_rmse_m\": " + num(rpe.trans_rmse_m) + ", \"trans_mean_m\": " + num(rpe.trans_mean_m) +
         ", \"rot_rmse_deg\": " + num(rpe.rot_rmse_deg) + ", \"rot_mean_deg\": " + num(rpe.rot_mean_deg) + "},\n";
    j += "  \"alignment_T_ref_est\": [";
    const Eigen::Matrix4d M = ate.T_ref_est.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) j += (r + c ? ", " : "") + num(M(r, c));
    j += "]\n}\n";
    outs.write(a.str("json"), [&](const std::string& f) { io::writeTextFile(f, j); });
    outs.commit();
  }
  const double write_ms = t.lap();
  std::printf("traj-eval: est %s (%s, %zu poses), ref %s (%s, %zu poses): %d pairs matched %s\n", est_path.c_str(),
              io::toString(est_fmt), est.size(), ref_path.c_str(), io::toString(ref_fmt), ref.size(), ate.pairs,
              match.c_str());
  std::printf("ATE rmse %.5f m  mean %.5f m  median %.5f m  max %.5f m  (rigid Horn/Umeyama alignment, no scale)\n",
              ate.rmse_m, ate.mean_m, ate.median_m, ate.max_m);
  std::printf("path length %.3f m (estimate, matched poses)\n", ate.path_length_m);
  if (rpe.pairs > 0)
    std::printf("RPE delta %d: %d pairs, trans rmse %.5f m  mean %.5f m, rot rmse %.4f deg  mean %.4f deg\n", delta,
                rpe.pairs, rpe.trans_rmse_m, rpe.trans_mean_m, rpe.rot_rmse_deg, rpe.rot_mean_deg);
  else
    std::printf("RPE delta %d: no pair (%d matched poses)\n", delta, ate.pairs);
  std::printf("traj-eval: %.2f ms (read %.2f, eval %.2f, write %.2f)\n", total.ms(), read_ms, eval_ms, write_ms);
  return 0;
}

}  // namespace terramap::app
