// V-disparity ground plane and MaxWins (Yi, Song & Cho 2014 sec. 4.1); the method is described
// in vdisparity.hpp.
#include "terramap/vision/vdisparity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), f, a, b, c);
  return buf;
}

/// The reduced depth image of step 1: one entry per block.
struct Blocks {
  int rows = 0, cols = 0, s = 1;
  std::vector<float> z;        // block mean depth (m), 0 = none
  std::vector<double> up, vp;  // u' per block column, v' per block row
  int valid = 0;
};

void checkInputs(const cv::Mat& depth, const PinholeIntrinsics& K, const VDisparityParams& p) {
  p.validate();
  K.validate();
  require(!depth.empty() && depth.type() == CV_32FC1, "ground plane: the depth image must be CV_32FC1 (metres)");
  require(depth.cols == K.width && depth.rows == K.height,
          "ground plane: depth image " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
              " does not match the intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height));
}

Blocks reduce(const cv::Mat& depth, const PinholeIntrinsics& K, const VDisparityParams& p) {
  Blocks b;
  b.s = p.subsample;
  b.rows = depth.rows / b.s;
  b.cols = depth.cols / b.s;
  b.z.assign(size_t(b.rows) * b.cols, 0.f);
  b.up.resize(b.cols);
  b.vp.resize(b.rows);
  const double half = (b.s - 1) / 2.0;
  for (int j = 0; j < b.cols; ++j) b.up[j] = (j * b.s + half - K.cx) / K.fx;
  for (int i = 0; i < b.rows; ++i) b.vp[i] = (i * b.s + half - K.cy) / K.fy;
  const float zmin = float(p.min_depth_m), zmax = float(p.max_depth_m);
  const int need = std::max(1, b.s * b.s / 2);
  std::vector<float> sum(b.cols), lo(b.cols), hi(b.cols);
  std::vector<int> cnt(b.cols);
  for (int i = 0; i < b.rows; ++i) {
    std::fill(sum.begin(), sum.end(), 0.f);
    std::fill(cnt.begin(), cnt.end(), 0);
    std::fill(lo.begin(), lo.end(), 1e30f);
    std::fill(hi.begin(), hi.end(), 0.f);
    for (int r = 0; r < b.s; ++r) {
      const float* row = depth.ptr<float>(i * b.s + r);
      for (int j = 0; j < b.cols; ++j)
        for (int c = 0; c < b.s; ++c) {
          const float z = row[j * b.s + c];
          if (!(z >= zmin && z <= zmax)) continue;  // also NaN
          sum[j] += 1.f / z;  // inverse depth: linear in the image for a plane, and the sensor's noise is constant in it
          ++cnt[j];
          lo[j] = std::min(lo[j], z);
          hi[j] = std::max(hi[j], z);
        }
    }
    for (int j = 0; j < b.cols; ++j) {
      if (cnt[j] < need) continue;
      const float mean = float(cnt[j]) / sum[j];
      if (hi[j] - lo[j] > float(p.block_spread) * mean) continue;  // straddles a depth edge
      b.z[size_t(i) * b.cols + j] = mean;
      ++b.valid;
    }
  }
  return b;
}

/// Step 2: votes per (block row, disparity bin).
cv::Mat vdisparity(const Blocks& b, double fxb, const VDisparityParams& p) {
  const int bins = int(std::ceil(fxb / p.min_depth_m / p.disparity_bin_px)) + 1;
  cv::Mat vd(b.rows, std::min(bins, 1 << 14), CV_32SC1, cv::Scalar(0));
  for (int i = 0; i < b.rows; ++i) {
    int* row = vd.ptr<int>(i);
    for (int j = 0; j < b.cols; ++j) {
      const float z = b.z[size_t(i) * b.cols + j];
      if (z <= 0) continue;
      const int k = int(fxb / z / p.disparity_bin_px);
      if (k >= 0 && k < vd.cols) ++row[k];
    }
  }
  return vd;
}

/// The plane (alpha, beta, gamma) of 1/z = alpha u' + beta v' + gamma as n, d.
bool planeOf(const Eigen::Vector3d& abc, Eigen::Vector3d& n, double& d) {
  const double norm = abc.norm();
  if (!(norm > 0) || !std::isfinite(norm)) return false;
  d = 1.0 / norm;
  n = -abc * d;
  return true;
}

std::string plausibility(const Eigen::Vector3d& n, double d, const VDisparityParams& p) {
  const double tilt = std::acos(std::clamp(-n.y(), -1.0, 1.0)) / kDeg;
  if (d < p.min_camera_height_m || d > p.max_camera_height_m)
    return fmt("the plane is %.2f m from the camera, outside [%.2f, %.2f] m", d, p.min_camera_height_m,
               p.max_camera_height_m);
  if (tilt > p.max_tilt_deg)
    return fmt("the plane normal is %.1f deg from the camera's -y axis (max_tilt_deg %.1f)", tilt, p.max_tilt_deg);
  return {};
}

}  // namespace

const Settings<VDisparityParams>& VDisparityParams::settings() {
  using P = VDisparityParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("subsample", [](auto& p) -> auto& { return p.subsample; }, "", range::closed(1, 16),
                "block size of the reduced depth image (pixels)"),
      number<P>("block_spread", [](auto& p) -> auto& { return p.block_spread; }, "", range::leftOpen(0, 1),
                "a block whose depths spread by more than this share of their mean is dropped"),
      number<P>("min_depth_m", [](auto& p) -> auto& { return p.min_depth_m; }, "m", range::above(0),
                "nearer depths are ignored"),
      number<P>("max_depth_m", [](auto& p) -> auto& { return p.max_depth_m; }, "m", range::above(0),
                "farther depths are ignored (beyond min_depth_m)"),
      number<P>("baseline_m", [](auto& p) -> auto& { return p.baseline_m; }, "m", range::leftOpen(0, 10),
                "virtual baseline of D = fx b / z (Kinect's 7.5 cm)"),
      number<P>("disparity_bin_px", [](auto& p) -> auto& { return p.disparity_bin_px; }, "px", range::leftOpen(0, 10),
                "V-disparity column width (pixels of disparity)"),
      number<P>("line_tolerance_bins", [](auto& p) -> auto& { return p.line_tolerance_bins; }, "", range::closed(0.5, 50),
                "a line's support: votes within this many columns of it"),
      number<P>("ransac_iterations", [](auto& p) -> auto& { return p.ransac_iterations; }, "", range::closed(1, 100000),
                "RANSAC line hypotheses"),
      number<P>("seed", [](auto& p) -> auto& { return p.seed; }, "", range::closed(0, 4294967295.0),
                "RANSAC seed (the result is deterministic for a seed)"),
      number<P>("min_camera_height_m", [](auto& p) -> auto& { return p.min_camera_height_m; }, "m", range::above(0),
                "plausible ground: camera height above it at least"),
      number<P>("max_camera_height_m", [](auto& p) -> auto& { return p.max_camera_height_m; }, "m", range::above(0),
                "plausible ground: camera height above it at most (beyond min_camera_height_m)"),
      number<P>("max_tilt_deg", [](auto& p) -> auto& { return p.max_tilt_deg; }, "degrees", range::open(0, 90),
                "plausible ground: normal within this of the camera's -y axis"),
      number<P>("refine_band_px", [](auto& p) -> auto& { return p.refine_band_px; }, "px", range::leftOpen(0, 20),
                "plane inliers: within this disparity of the plane (3x in the first pass)"),
      number<P>("refine_iterations", [](auto& p) -> auto& { return p.refine_iterations; }, "", range::closed(0, 20),
                "least-squares passes (0: the V-disparity line's plane, no roll)"),
      number<P>("min_ground_share", [](auto& p) -> auto& { return p.min_ground_share; }, "", range::closed(0, 1),
                "failed when plane inliers are fewer than this share of the valid blocks"),
      number<P>("min_ground_blocks", [](auto& p) -> auto& { return p.min_ground_blocks; }, "", range::atLeast(3),
                "failed when plane inliers are fewer blocks than this"),
      number<P>("max_below_share", [](auto& p) -> auto& { return p.max_below_share; }, "", range::closed(0, 1),
                "failed when more than this share of the valid blocks lie more than obstacle_height_m below the plane"),
      number<P>("obstacle_height_m", [](auto& p) -> auto& { return p.obstacle_height_m; }, "m", range::above(0),
                "obstacle: farther than this from the plane"),
      number<P>("max_ground_slope_deg", [](auto& p) -> auto& { return p.max_ground_slope_deg; }, "degrees", range::leftOpen(0, 90),
                "obstacle: a block whose slope to a neighbour block exceeds this (90 = off)"),
      number<P>("max_step_m", [](auto& p) -> auto& { return p.max_step_m; }, "m", range::above(0),
                "obstacle: a block more than this above or below a neighbour block of the same surface (a large value: off)"),
      number<P>("layer_m", [](auto& p) -> auto& { return p.layer_m; }, "m", range::closed(0, 10),
                "ground heights rounded to layers of this size; where two meet, the lower pixel is obstacle (0 = off)"),
  };
  return t;
}

void VDisparityParams::validate() const {
  checkSettings(settings(), *this, "ground plane");
  // What one setting's range cannot say.
  require(max_depth_m > min_depth_m, "ground plane: max_depth_m must be > min_depth_m");
  require(max_camera_height_m > min_camera_height_m, "ground plane: max_camera_height_m must be > min_camera_height_m");
}

cv::Mat computeVDisparity(const cv::Mat& depth, const PinholeIntrinsics& intrinsics, const VDisparityParams& params) {
  checkInputs(depth, intrinsics, params);
  return vdisparity(reduce(depth, intrinsics, params), intrinsics.fx * params.baseline_m, params);
}

GroundPlaneResult estimateGroundPlane(const cv::Mat& depth, const PinholeIntrinsics& K, const VDisparityParams& p,
                                      cv::Mat* pixel_class) {
  checkInputs(depth, K, p);
  Timer timer;
  GroundPlaneResult r;
  const double fxb = K.fx * p.baseline_m;  // D = fxb / z
  const Blocks b = reduce(depth, K, p);
  r.valid_blocks = b.valid;
  const cv::Mat vd = vdisparity(b, fxb, p);
  const int bins = vd.cols;

  auto fail = [&](const std::string& why) {
    r.status = Status::kFailed;
    r.message = why;
    if (pixel_class) {
      pixel_class->create(depth.size(), CV_8UC1);
      r.ground_pixels = r.obstacle_pixels = r.no_depth_pixels = 0;
      for (int v = 0; v < depth.rows; ++v) {
        const float* z = depth.ptr<float>(v);
        uint8_t* c = pixel_class->ptr<uint8_t>(v);
        for (int u = 0; u < depth.cols; ++u) {
          const bool ok = z[u] >= p.min_depth_m && z[u] <= p.max_depth_m;
          c[u] = ok ? kPixelObstacle : kPixelNoDepth;
          (ok ? r.obstacle_pixels : r.no_depth_pixels)++;
        }
      }
    }
    r.ms = timer.ms();
    return r;
  };
  if (b.valid < p.min_ground_blocks)
    return fail("only " + std::to_string(b.valid) + " depth blocks (min_ground_blocks " +
                std::to_string(p.min_ground_blocks) + "): no ground line in the V-disparity map");

  // Step 3: RANSAC over the cells of the V-disparity map, weighted by their votes. Row prefix sums
  // make a line's support O(rows).
  cv::Mat prefix(vd.rows, bins + 1, CV_32SC1);
  std::vector<cv::Point> cells;  // (bin, row)
  std::vector<double> cum;       // cumulative weights of cells
  double total = 0;
  for (int i = 0; i < vd.rows; ++i) {
    const int* row = vd.ptr<int>(i);
    int* pre = prefix.ptr<int>(i);
    pre[0] = 0;
    for (int k = 0; k < bins; ++k) {
      pre[k + 1] = pre[k] + row[k];
      if (row[k] >= 2) {
        cells.emplace_back(k, i);
        total += row[k];
        cum.push_back(total);
      }
    }
  }
  const double half = (b.s - 1) / 2.0;
  // Line in block-row space: bin(i) = A i + C (bins). Its plane (no roll):
  auto linePlane = [&](double A, double C, Eigen::Vector3d& abc) {
    // D(v) = bin * binpx; slope per image row a = A binpx / s; value at cy c = (A i_cy + C) binpx.
    const double a = A * p.disparity_bin_px / b.s;
    const double i_cy = (K.cy - half) / b.s;
    const double c = (A * i_cy + C) * p.disparity_bin_px;
    abc = Eigen::Vector3d(0, a * K.fy / fxb, c / fxb);
  };
  auto support = [&](double A, double C) {
    int s = 0;
    for (int i = 0; i < vd.rows; ++i) {
      const double k = A * i + C;
      const int k0 = std::max(0, int(std::ceil(k - p.line_tolerance_bins)));
      const int k1 = std::min(bins - 1, int(std::floor(k + p.line_tolerance_bins)));
      if (k1 >= k0) s += prefix.at<int>(i, k1 + 1) - prefix.at<int>(i, k0);
    }
    return s;
  };
  int best = -1;
  double bestA = 0, bestC = 0;
  if (cells.size() >= 2) {
    std::mt19937 rng(p.seed);
    std::uniform_real_distribution<double> u(0.0, total);
    auto pick = [&]() {
      const size_t idx = size_t(std::lower_bound(cum.begin(), cum.end(), u(rng)) - cum.begin());
      return cells[std::min(idx, cells.size() - 1)];
    };
    for (int it = 0; it < p.ransac_iterations; ++it) {
      const cv::Point c1 = pick(), c2 = pick();
      if (std::abs(c1.y - c2.y) < 2) continue;
      const double A = double(c2.x - c1.x) / double(c2.y - c1.y);
      const double C = c1.x - A * c1.y;
      if (A <= 0) continue;  // the ground's disparity grows downwards
      Eigen::Vector3d abc, n;
      double d = 0;
      linePlane(A, C, abc);
      if (!planeOf(abc, n, d) || !plausibility(n, d, p).empty()) continue;
      const int s = support(A, C);
      if (s > best) {
        best = s;
        bestA = A;
        bestC = C;
      }
    }
  }
  if (best < p.min_ground_blocks)
    return fail(best < 0 ? "no plausible ground line in the V-disparity map"
                         : "the best ground line of the V-disparity map has " + std::to_string(best) +
                               " votes (min_ground_blocks " + std::to_string(p.min_ground_blocks) + ")");
  r.line_votes = best;
  r.line_slope = bestA * p.disparity_bin_px / b.s;
  r.line_disparity_at_cy = (bestA * (K.cy - half) / b.s + bestC) * p.disparity_bin_px;

  // Step 4: least squares in inverse depth over the blocks near the plane (1/z linear in u', v').
  Eigen::Vector3d abc;
  linePlane(bestA, bestC, abc);
  int inliers = 0;
  double sq = 0;
  auto select = [&](const Eigen::Vector3d& x, double band, Eigen::Matrix3d* AtA, Eigen::Vector3d* Atb) {
    inliers = 0;
    sq = 0;
    for (int i = 0; i < b.rows; ++i)
      for (int j = 0; j < b.cols; ++j) {
        const float z = b.z[size_t(i) * b.cols + j];
        if (z <= 0) continue;
        const double w = 1.0 / z;
        const double e = fxb * (w - (x[0] * b.up[j] + x[1] * b.vp[i] + x[2]));
        if (std::abs(e) > band) continue;
        ++inliers;
        sq += e * e;
        if (AtA) {
          const Eigen::Vector3d a(b.up[j], b.vp[i], 1.0);
          *AtA += a * a.transpose();
          *Atb += a * w;
        }
      }
  };
  for (int pass = 0; pass < p.refine_iterations; ++pass) {
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
    select(abc, p.refine_band_px * (pass == 0 ? 3.0 : 1.0), &AtA, &Atb);
    if (inliers < p.min_ground_blocks) break;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(AtA);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Vector3d x = ldlt.solve(Atb);
    if (!x.allFinite()) break;
    abc = x;
  }
  select(abc, p.refine_band_px, nullptr, nullptr);
  r.inlier_blocks = inliers;
  r.rms_disparity_px = inliers > 0 ? std::sqrt(sq / inliers) : 0.0;
  Eigen::Vector3d n;
  double d = 0;
  if (!planeOf(abc, n, d)) return fail("the ground plane fit is degenerate");
  const std::string why = plausibility(n, d, p);
  if (!why.empty()) return fail("refined ground plane rejected: " + why);
  if (inliers < p.min_ground_blocks)
    return fail("the ground plane has " + std::to_string(inliers) + " inlier blocks (min_ground_blocks " +
                std::to_string(p.min_ground_blocks) + ")");
  if (inliers < p.min_ground_share * b.valid)
    return fail(fmt("the ground plane holds %.1f%% of the depth blocks (min_ground_share %.1f%%)",
                    100.0 * inliers / b.valid, 100.0 * p.min_ground_share));
  // The ground is the lowest surface in view: a plane with much of the scene below it (a table
  // top, a seat, a slanted wall when the floor is out of view) is not the ground.
  int below = 0;
  for (int i = 0; i < b.rows; ++i)
    for (int j = 0; j < b.cols; ++j) {
      const float z = b.z[size_t(i) * b.cols + j];
      if (z > 0 && z * (n.x() * b.up[j] + n.y() * b.vp[i] + n.z()) + d < -p.obstacle_height_m) ++below;
    }
  r.below_share = double(below) / b.valid;
  if (r.below_share > p.max_below_share)
    return fail(fmt("%.1f%% of the depth blocks lie more than %.2f m below the plane found (max_below_share %.1f%%): "
                    "not the ground",
                    100.0 * r.below_share, p.obstacle_height_m, 100.0 * p.max_below_share));
  r.normal = n;
  r.d = d;
  r.pitch_deg = std::atan2(-n.z(), -n.y()) / kDeg;
  r.roll_deg = std::asin(std::clamp(n.x(), -1.0, 1.0)) / kDeg;
  r.status = Status::kOk;

  // Step 5: pixels. Block surface normals (central differences of the block points) flag steep
  // surfaces; heights come from every pixel.
  if (pixel_class) {
    const bool slope_test = p.max_ground_slope_deg < 90 || std::isfinite(p.max_step_m);
    std::vector<uint8_t> steep(size_t(b.rows) * b.cols, 0);
    if (slope_test) {
      auto P = [&](int i, int j) {
        const double z = b.z[size_t(i) * b.cols + j];
        return Eigen::Vector3d(z * b.up[j], z * b.vp[i], z);
      };
      auto zat = [&](int i, int j) -> float {
        if (i < 0 || j < 0 || i >= b.rows || j >= b.cols) return 0.f;
        return b.z[size_t(i) * b.cols + j];
      };
      const double tan_max = std::tan(p.max_ground_slope_deg * kDeg);
      // A block is steep when the slope to any of its 4 neighbours (on the same surface: depths
      // within 15 %) exceeds max_ground_slope_deg (rise along n over the run across it), or the
      // rise alone exceeds max_step_m (a far kerb, whose face is one or two blocks).
      for (int i = 0; i < b.rows; ++i)
        for (int j = 0; j < b.cols; ++j) {
          const float z = zat(i, j);
          if (z <= 0) continue;
          const Eigen::Vector3d X = P(i, j);
          const int di[4] = {0, 0, 1, -1}, dj[4] = {1, -1, 0, 0};
          for (int k = 0; k < 4; ++k) {
            const float zn = zat(i + di[k], j + dj[k]);
            if (!(zn > 0 && std::abs(zn - z) < 0.15f * z)) continue;
            const Eigen::Vector3d D = P(i + di[k], j + dj[k]) - X;
            const double rise = std::abs(D.dot(n));
            const double run = (D - D.dot(n) * n).norm();
            if (rise > tan_max * run || rise > p.max_step_m) {
              steep[size_t(i) * b.cols + j] = 1;
              break;
            }
          }
        }
      // One block of dilation closes the gaps of a thin step (a far kerb), so that the ground on
      // either side of it falls into separate MaxWins regions.
      cv::Mat sm(b.rows, b.cols, CV_8UC1, steep.data());
      cv::dilate(sm.clone(), sm, cv::Mat());
    }
    pixel_class->create(depth.size(), CV_8UC1);
    std::vector<double> ux(depth.cols);
    for (int u = 0; u < depth.cols; ++u) ux[u] = n.x() * (u - K.cx) / K.fx + n.z();
    const float zmin = float(p.min_depth_m), zmax = float(p.max_depth_m);
    // Ground layer per pixel (height rounded to layer_m), to split terraces below.
    const bool layers = p.layer_m > 0;
    cv::Mat layer;
    if (layers) layer.create(depth.size(), CV_8SC1);
    for (int v = 0; v < depth.rows; ++v) {
      const float* z = depth.ptr<float>(v);
      uint8_t* c = pixel_class->ptr<uint8_t>(v);
      int8_t* ly = layers ? layer.ptr<int8_t>(v) : nullptr;
      const double vy = n.y() * (v - K.cy) / K.fy;
      const int bi = std::min(v / b.s, b.rows - 1);
      const uint8_t* st = steep.data() + size_t(std::max(bi, 0)) * b.cols;
      for (int u = 0; u < depth.cols; ++u) {
        if (!(z[u] >= zmin && z[u] <= zmax)) {
          c[u] = kPixelNoDepth;
          continue;
        }
        const double h = z[u] * (ux[u] + vy) + d;  // height above the plane (m)
        const bool obstacle = std::abs(h) > p.obstacle_height_m ||
                              (slope_test && bi >= 0 && st[std::min(u / b.s, b.cols - 1)]);
        c[u] = obstacle ? kPixelObstacle : kPixelGround;
        if (ly) ly[u] = int8_t(std::clamp(std::floor(h / p.layer_m + 0.5), -100.0, 100.0));
      }
    }
    // Where two ground layers touch (a kerb whose face the block tests missed: far away, seen
    // edge-on), the lower pixel becomes obstacle: no MaxWins region spans two layers.
    if (layers)
      for (int v = 0; v < depth.rows; ++v) {
        uint8_t* c = pixel_class->ptr<uint8_t>(v);
        uint8_t* cd = v + 1 < depth.rows ? pixel_class->ptr<uint8_t>(v + 1) : nullptr;
        const int8_t* ly = layer.ptr<int8_t>(v);
        const int8_t* lyd = cd ? layer.ptr<int8_t>(v + 1) : nullptr;
        for (int u = 0; u < depth.cols; ++u) {
          if (c[u] != kPixelGround) continue;
          if (u + 1 < depth.cols && c[u + 1] == kPixelGround && ly[u + 1] != ly[u])
            (ly[u + 1] < ly[u] ? c[u + 1] : c[u]) = kPixelObstacle;
          if (c[u] == kPixelGround && cd && cd[u] == kPixelGround && lyd[u] != ly[u])
            (lyd[u] < ly[u] ? cd[u] : c[u]) = kPixelObstacle;
        }
      }
    r.ground_pixels = cv::countNonZero(*pixel_class == kPixelGround);
    r.obstacle_pixels = cv::countNonZero(*pixel_class == kPixelObstacle);
    r.no_depth_pixels = depth.rows * depth.cols - r.ground_pixels - r.obstacle_pixels;
  }
  r.ms = timer.ms();
  return r;
}

cv::Mat maxWinsTerrain(const cv::Mat& pixel_class, const cv::Mat& terrain) {
  require(!pixel_class.empty() && pixel_class.type() == CV_8UC1, "MaxWins: pixel_class must be CV_8UC1");
  require(terrain.type() == CV_8UC1 && terrain.size() == pixel_class.size(),
          "MaxWins: terrain must be CV_8UC1 of the pixel_class size");
  const cv::Mat ground = pixel_class == kPixelGround;
  cv::Mat comp;
  const int ncomp = cv::connectedComponents(ground, comp, 4, CV_32S);
  int nclass = 0;
  for (int v = 0; v < terrain.rows; ++v) {
    const uint8_t* t = terrain.ptr<uint8_t>(v);
    const uint8_t* g = ground.ptr<uint8_t>(v);
    for (int u = 0; u < terrain.cols; ++u)
      if (g[u] && t[u] != 255) nclass = std::max(nclass, t[u] + 1);
  }
  cv::Mat out(pixel_class.size(), CV_8UC1, cv::Scalar(255));
  if (nclass == 0) return out;
  std::vector<int> votes(size_t(ncomp) * nclass, 0);
  for (int v = 0; v < terrain.rows; ++v) {
    const uint8_t* t = terrain.ptr<uint8_t>(v);
    const int* c = comp.ptr<int>(v);
    for (int u = 0; u < terrain.cols; ++u)
      if (c[u] > 0 && t[u] != 255) ++votes[size_t(c[u]) * nclass + t[u]];
  }
  std::vector<uint8_t> winner(ncomp, 255);
  for (int k = 1; k < ncomp; ++k) {
    int best = 0;
    for (int cl = 0; cl < nclass; ++cl)
      if (votes[size_t(k) * nclass + cl] > best) {  // strict: a tie keeps the lower id
        best = votes[size_t(k) * nclass + cl];
        winner[k] = uint8_t(cl);
      }
  }
  for (int v = 0; v < out.rows; ++v) {
    const int* c = comp.ptr<int>(v);
    uint8_t* o = out.ptr<uint8_t>(v);
    for (int u = 0; u < out.cols; ++u)
      if (c[u] > 0) o[u] = winner[c[u]];
  }
  return out;
}

}  // namespace terramap
