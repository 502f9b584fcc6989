// RGB-D ICP, Yi, Song & Cho 2014 sec. 4.2, Algorithm 3 (after Henry et al. 2010).
//   (0)-(1) Harris corners + ORB descriptors, lifted to 3D by depth;
//   (2)     RANSAC three-point rigid alignment of the matched features, refit on the inliers;
//   (3)-(6) ICP from the RANSAC pose: Gauss-Newton on
//           alpha * 1/|A_f| sum |T f_s - f_t|^2 + (1 - alpha) * 1/|A| sum w ((T p_s - p_t) . n_t)^2
//           (line (5)), dense correspondences by projective association on a depth pyramid
//           (line (4)), until the update is small or the iterations are spent (line (6));
//   fallback: the motion model starts the ICP when RANSAC finds too few inliers (sec. 4.2, last
//   sentence: "odometry data of the robot"; here the constant-velocity prediction).
#include "terramap/mapping/rgbd_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// One pyramid level: vertex and normal maps in the camera frame (x NaN = invalid).
struct Level {
  int w = 0, h = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  cv::Mat depth;                   // CV_32F metres, 0 = none
  cv::Mat zs, tmp;                 // scratch of this size (cv::Mat::create reallocates on a size change)
  std::vector<Eigen::Vector3f> v;  // w*h
  std::vector<Eigen::Vector3f> n;  // w*h
};

// A prepared frame: its pyramid and its 3D features.
struct Frame {
  std::vector<Level> levels;
  std::vector<Eigen::Vector3f> kp3;  // one per descriptor row
  cv::Mat desc;                      // CV_8U, 32 bytes per row (ORB)
  int features = 0;
  cv::Mat gray, gray_half, mask;     // scratch
};

void checkInput(const cv::Mat& color, const cv::Mat& depth, const PinholeIntrinsics& K) {
  require(!color.empty() && !depth.empty(), "rgbd odometry: empty colour or depth image");
  require(color.type() == CV_8UC3 || color.type() == CV_8UC1,
          "rgbd odometry: colour must be CV_8UC3 (BGR) or CV_8UC1");
  require(depth.type() == CV_32FC1, "rgbd odometry: depth must be CV_32FC1 (metres)");
  require(color.cols == K.width && color.rows == K.height && depth.cols == K.width &&
              depth.rows == K.height,
          "rgbd odometry: colour " + std::to_string(color.cols) + "x" + std::to_string(color.rows) +
              " and depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
              " must both be " + std::to_string(K.width) + "x" + std::to_string(K.height));
}

// Depth with invalid values (NaN, out of range) set to 0, into `out` (its buffer reused).
void cleanDepth(const cv::Mat& depth, const RgbdOdometryParams& p, cv::Mat& out) {
  out.create(depth.size(), CV_32F);
  const float lo = static_cast<float>(p.min_depth_m), hi = static_cast<float>(p.max_depth_m);
  for (int r = 0; r < depth.rows; ++r) {
    const float* s = depth.ptr<float>(r);
    float* d = out.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) d[c] = (s[c] >= lo && s[c] <= hi) ? s[c] : 0.f;
  }
}

// 2x2 block average of the valid depths when they agree (else the first valid one): no flying
// pixels across depth edges.
void downsampleDepth(const cv::Mat& d, float edge_ratio, cv::Mat& out) {
  out.create(d.rows / 2, d.cols / 2, CV_32F);
  for (int r = 0; r < out.rows; ++r) {
    const float* a = d.ptr<float>(2 * r);
    const float* b = d.ptr<float>(2 * r + 1);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      const float z[4] = {a[2 * c], a[2 * c + 1], b[2 * c], b[2 * c + 1]};
      float ref = 0;
      for (float x : z)
        if (x > 0) { ref = x; break; }
      float sum = 0;
      int cnt = 0;
      for (float x : z)
        if (x > 0 && std::abs(x - ref) <= edge_ratio * ref) { sum += x; ++cnt; }
      o[c] = cnt ? sum / cnt : 0.f;
    }
  }
}

// Vertex map from the raw depth; normals from central differences of a binomially smoothed depth
// (normalised convolution over valid pixels: noise-robust, holes left out), a depth jump in the
// raw depth breaks them.
void buildMaps(Level& L, float edge_ratio, int passes, cv::Mat& zs, cv::Mat& tmp) {
  const int w = L.w, h = L.h;
  const Eigen::Vector3f nan(kNaN, kNaN, kNaN);
  L.v.resize(static_cast<size_t>(w) * h);  // buffers reused frame after frame (no page faults)
  L.n.resize(static_cast<size_t>(w) * h);
  {
  const float ifx = 1.f / L.fx, ify = 1.f / L.fy;
  for (int r = 0; r < h; ++r) {
    const float* z = L.depth.ptr<float>(r);
    Eigen::Vector3f* v = &L.v[static_cast<size_t>(r) * w];
    for (int c = 0; c < w; ++c)
      v[c] = z[c] > 0 ? Eigen::Vector3f((c - L.cx) * ifx * z[c], (r - L.cy) * ify * z[c], z[c]) : nan;
  }
  }
  for (int c = 0; c < w; ++c) L.n[c] = L.n[static_cast<size_t>(h - 1) * w + c] = nan;
  // Normalised convolution with the 3x3 binomial kernel [1 2 1]^T [1 2 1] / 16, `passes` times:
  // zs = K * (z m) / K * m over the valid pixels m.
  zs.create(L.depth.size(), CV_32F);
  L.depth.copyTo(zs);
  if (passes > 0) {
    tmp.create(h, w, CV_32F);
    cv::Mat& m = tmp;
    for (int r = 0; r < h; ++r) {
      const float* z = L.depth.ptr<float>(r);
      float* mm = m.ptr<float>(r);
      for (int c = 0; c < w; ++c) mm[c] = z[c] > 0 ? 1.f : 0.f;
    }
    static thread_local std::vector<float> hz, hm;  // scratch kept between frames: fresh pages cost
    hz.resize(static_cast<size_t>(w) * h);       // more than the filter (page faults)
    hm.resize(static_cast<size_t>(w) * h);
    for (int pass = 0; pass < passes; ++pass) {
      for (int r = 0; r < h; ++r) {  // horizontal [1 2 1], replicated border
        const float* z = zs.ptr<float>(r);
        const float* mm = m.ptr<float>(r);
        float* oz = &hz[static_cast<size_t>(r) * w];
        float* om = &hm[static_cast<size_t>(r) * w];
        oz[0] = 3 * z[0] * mm[0] + z[1] * mm[1];
        om[0] = 3 * mm[0] + mm[1];
        for (int c = 1; c + 1 < w; ++c) {
          oz[c] = z[c - 1] * mm[c - 1] + 2 * z[c] * mm[c] + z[c + 1] * mm[c + 1];
          om[c] = mm[c - 1] + 2 * mm[c] + mm[c + 1];
        }
        oz[w - 1] = 3 * z[w - 1] * mm[w - 1] + z[w - 2] * mm[w - 2];
        om[w - 1] = 3 * mm[w - 1] + mm[w - 2];
      }
      for (int r = 0; r < h; ++r) {  // vertical [1 2 1], then the ratio
        const int ru = std::max(0, r - 1), rd = std::min(h - 1, r + 1);
        const float* zu = &hz[static_cast<size_t>(ru) * w];
        const float* z0 = &hz[static_cast<size_t>(r) * w];
        const float* zd = &hz[static_cast<size_t>(rd) * w];
        const float* mu = &hm[static_cast<size_t>(ru) * w];
        const float* m0 = &hm[static_cast<size_t>(r) * w];
        const float* md = &hm[static_cast<size_t>(rd) * w];
        const float* raw = L.depth.ptr<float>(r);
        float* out = zs.ptr<float>(r);
        float* mo = m.ptr<float>(r);
        for (int c = 0; c < w; ++c) {
          const float num = zu[c] + 2 * z0[c] + zd[c];
          const float den = mu[c] + 2 * m0[c] + md[c];
          const bool ok = raw[c] > 0 && den > 1e-3f;
          out[c] = ok ? num / den : 0.f;
          mo[c] = ok ? 1.f : 0.f;
        }
      }
    }
  }
  const float ifx = 1.f / L.fx, ify = 1.f / L.fy;
  static thread_local std::vector<float> xs, ys;  // ray slopes
  xs.resize(static_cast<size_t>(w));
  ys.resize(static_cast<size_t>(h));
  for (int c = 0; c < w; ++c) xs[c] = (c - L.cx) * ifx;
  for (int r = 0; r < h; ++r) ys[r] = (r - L.cy) * ify;
  for (int r = 1; r + 1 < h; ++r) {
    const float* zm = L.depth.ptr<float>(r - 1);
    const float* z0 = L.depth.ptr<float>(r);
    const float* zp = L.depth.ptr<float>(r + 1);
    const float* sm = zs.ptr<float>(r - 1);
    const float* s0 = zs.ptr<float>(r);
    const float* sp = zs.ptr<float>(r + 1);
    const float ym = ys[r - 1], y0 = ys[r], yp = ys[r + 1];
    Eigen::Vector3f* nrow = &L.n[static_cast<size_t>(r) * w];
    const Eigen::Vector3f* vrow = &L.v[static_cast<size_t>(r) * w];
    nrow[0] = nrow[w - 1] = nan;
    for (int c = 1; c + 1 < w; ++c) {
      nrow[c] = nan;
      const float zc = z0[c];
      if (zc <= 0) continue;
      const float zl = z0[c - 1], zr = z0[c + 1], zu = zm[c], zd = zp[c];
      const float lim = 2.f * edge_ratio * zc;
      if (zl <= 0 || zr <= 0 || zu <= 0 || zd <= 0) continue;
      if (std::abs(zr - zl) > lim || std::abs(zd - zu) > lim) continue;
      // Central differences of the smoothed vertex map.
      const float a = s0[c + 1], b = s0[c - 1], u = sm[c], d = sp[c];
      const Eigen::Vector3f dx(xs[c + 1] * a - xs[c - 1] * b, y0 * (a - b), a - b);
      const Eigen::Vector3f dy(xs[c] * (d - u), yp * d - ym * u, d - u);
      Eigen::Vector3f nn = dx.cross(dy);
      const float len2 = nn.squaredNorm();
      if (!(len2 > 0)) continue;
      nn *= 1.f / std::sqrt(len2);
      if (nn.dot(vrow[c]) > 0) nn = -nn;  // towards the camera
      nrow[c] = nn;
    }
  }
}

// Fills f (its buffers reused) from one colour + depth pair.
void prepareFrame(const cv::Mat& color, const cv::Mat& depth_in, const PinholeIntrinsics& K,
                  const RgbdOdometryParams& p, Frame& f) {
  checkInput(color, depth_in, K);
  f.kp3.clear();
  f.features = 0;
  const float er = static_cast<float>(p.depth_edge_ratio);
  f.levels.resize(static_cast<size_t>(p.pyramid_levels));
  for (int l = 0; l < p.pyramid_levels; ++l) {
    Level& L = f.levels[l];
    if (l == 0) {
      cleanDepth(depth_in, p, L.depth);
      L.fx = float(K.fx); L.fy = float(K.fy); L.cx = float(K.cx); L.cy = float(K.cy);
    } else {
      const Level& P = f.levels[l - 1];
      downsampleDepth(P.depth, er, L.depth);
      // Pixel centres at integers: x' = (x + 0.5) / 2 - 0.5.
      L.fx = P.fx * 0.5f; L.fy = P.fy * 0.5f;
      L.cx = (P.cx + 0.5f) * 0.5f - 0.5f; L.cy = (P.cy + 0.5f) * 0.5f - 0.5f;
    }
    L.w = L.depth.cols;
    L.h = L.depth.rows;
    buildMaps(L, er, p.normal_smoothing_passes, L.zs, L.tmp);
  }

  // Lines (0)-(1): Harris corners where there is depth, ORB descriptors, lifted to 3D.
  cv::Mat& gray = f.gray;
  if (color.channels() == 3) cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  else color.copyTo(gray);
  const cv::Mat& d0 = f.levels[0].depth;
  std::vector<cv::Point2f> corners;
  if (p.feature_level == 0) {
    cv::compare(d0, 0, f.mask, cv::CMP_GT);
    cv::goodFeaturesToTrack(gray, corners, p.max_features, p.harris_quality, p.min_corner_distance_px,
                            f.mask, p.harris_block, true, p.harris_k);
  } else {
    // Corners found on the half-size image (a quarter of the cost), positions back at full size.
    cv::pyrDown(gray, f.gray_half);
    cv::compare(f.levels.size() > 1 ? f.levels[1].depth : d0(cv::Rect(0, 0, gray.cols / 2, gray.rows / 2)),
                0, f.mask, cv::CMP_GT);
    if (f.mask.size() != f.gray_half.size()) cv::resize(f.mask, f.mask, f.gray_half.size(), 0, 0, cv::INTER_NEAREST);
    cv::goodFeaturesToTrack(f.gray_half, corners, p.max_features, p.harris_quality,
                            std::max(1.0, p.min_corner_distance_px / 2), f.mask, p.harris_block, true, p.harris_k);
    for (auto& c : corners) c *= 2.f;  // pyrDown pixel i is centred on pixel 2i
  }
  f.desc.create(0, 32, CV_8U);
  std::vector<cv::KeyPoint> kps;
  kps.reserve(corners.size());
  for (const auto& c : corners) kps.emplace_back(c, 31.f, 0.f, 0.f, 0);
  if (!kps.empty()) {
    static thread_local cv::Ptr<cv::ORB> orb = cv::ORB::create(500, 1.2f, 1, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31);
    cv::Mat desc;
    orb->compute(gray, kps, desc);
    const Level& L = f.levels[0];
    std::vector<int> keep;
    for (size_t i = 0; i < kps.size(); ++i) {
      const int c = cvRound(kps[i].pt.x), r = cvRound(kps[i].pt.y);
      if (c < 1 || r < 1 || c + 1 >= L.w || r + 1 >= L.h) continue;
      const float z = d0.at<float>(r, c);
      if (z <= 0) continue;
      bool edge = false;  // corners on a depth edge have no single 3D position
      for (int dr = -1; dr <= 1 && !edge; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const float zz = d0.at<float>(r + dr, c + dc);
          if (zz <= 0 || std::abs(zz - z) > er * z) { edge = true; break; }
        }
      if (edge) continue;
      const float x = kps[i].pt.x, y = kps[i].pt.y;
      f.kp3.emplace_back((x - L.cx) / L.fx * z, (y - L.cy) / L.fy * z, z);
      keep.push_back(static_cast<int>(i));
    }
    f.desc.create(static_cast<int>(keep.size()), 32, CV_8U);
    for (size_t i = 0; i < keep.size(); ++i) desc.row(keep[i]).copyTo(f.desc.row(static_cast<int>(i)));
  }
  f.features = static_cast<int>(f.kp3.size());
}

struct Match { int s, t; };

// Ratio-test matches (source -> target), mutual best.
std::vector<Match> matchFeatures(const Frame& src, const Frame& tgt, const RgbdOdometryParams& p) {
  std::vector<Match> out;
  if (src.desc.rows < 2 || tgt.desc.rows < 2) return out;
  const int ns = src.desc.rows, nt = tgt.desc.rows;
  std::vector<int> best_s(ns, -1), best_t(nt, -1), bd_t(nt, 1 << 30);
  std::vector<int> bd_s(ns, 1 << 30), second_s(ns, 1 << 30);
  for (int i = 0; i < ns; ++i) {
    const uchar* a = src.desc.ptr<uchar>(i);
    for (int j = 0; j < nt; ++j) {
      const int d = cv::hal::normHamming(a, tgt.desc.ptr<uchar>(j), src.desc.cols);
      if (d < bd_s[i]) { second_s[i] = bd_s[i]; bd_s[i] = d; best_s[i] = j; }
      else if (d < second_s[i]) second_s[i] = d;
      if (d < bd_t[j]) { bd_t[j] = d; best_t[j] = i; }
    }
  }
  for (int i = 0; i < ns; ++i) {
    const int j = best_s[i];
    if (j < 0 || best_t[j] != i || bd_s[i] > p.max_hamming) continue;
    if (second_s[i] < (1 << 30) && bd_s[i] > p.match_ratio * second_s[i]) continue;
    out.push_back({i, j});
  }
  return out;
}

// Least-squares rigid transform (Umeyama 1991 / Horn 1987, no scale): dst ~ R src + t.
template <class GetS, class GetT>
bool rigidFit(int n, GetS gs, GetT gt, Eigen::Isometry3d& T) {
  if (n < 3) return false;
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) { ms += gs(i).template cast<double>(); mt += gt(i).template cast<double>(); }
  ms /= n; mt /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i)
    C += (gt(i).template cast<double>() - mt) * (gs(i).template cast<double>() - ms).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * S * svd.matrixV().transpose();
  if (!R.allFinite()) return false;
  T.setIdentity();
  T.linear() = R;
  T.translation() = mt - R * ms;
  return true;
}

// Squared feature inlier distance at target depth z: ransac_inlier_m^2 + (3 sigma(z))^2.
double featureThreshold2(double z, const RgbdOdometryParams& p) {
  const double sig = p.depth_sigma_k * z * z;
  return p.ransac_inlier_m * p.ransac_inlier_m + 9 * sig * sig;
}

struct RansacOut {
  bool ok = false;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::vector<Match> inliers;
};

// Line (2): three random matches -> rigid transform; the one with most inliers, refit on them.
RansacOut ransac(const Frame& src, const Frame& tgt, const std::vector<Match>& m,
                 const RgbdOdometryParams& p) {
  RansacOut out;
  const int n = static_cast<int>(m.size());
  if (n < std::max(3, p.min_inliers)) return out;
  std::mt19937 rng(p.ransac_seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  // Inlier distance grows with the depth noise (sigma = k z^2, Khoshelham & Elberink 2012).
  std::vector<float> thr2(m.size());
  for (size_t i = 0; i < m.size(); ++i) thr2[i] = float(featureThreshold2(tgt.kp3[m[i].t].z(), p));
  const float len_tol = float(2 * p.ransac_inlier_m);
  auto countInliers = [&](const Eigen::Isometry3d& Td, std::vector<Match>* keep) {
    const Eigen::Matrix3f R = Td.linear().cast<float>();
    const Eigen::Vector3f t = Td.translation().cast<float>();
    int c = 0;
    for (size_t i = 0; i < m.size(); ++i) {
      const Match& mm = m[i];
      if ((R * src.kp3[mm.s] + t - tgt.kp3[mm.t]).squaredNorm() < thr2[i]) {
        ++c;
        if (keep) keep->push_back(mm);
      }
    }
    return c;
  };
  int best = 0;
  Eigen::Isometry3d bestT = Eigen::Isometry3d::Identity();
  for (int it = 0; it < p.ransac_iterations; ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3f s[3] = {src.kp3[m[a].s], src.kp3[m[b].s], src.kp3[m[c].s]};
    const Eigen::Vector3f t[3] = {tgt.kp3[m[a].t], tgt.kp3[m[b].t], tgt.kp3[m[c].t]};
    // A rigid motion keeps distances: reject inconsistent or degenerate triples early.
    bool bad = false;
    for (int i = 0; i < 3 && !bad; ++i) {
      const int j = (i + 1) % 3;
      const float ds = (s[i] - s[j]).norm(), dt = (t[i] - t[j]).norm();
      const float tol = len_tol + float(6 * p.depth_sigma_k) * (s[i].z() * s[i].z() + s[j].z() * s[j].z());
      if (std::abs(ds - dt) > tol || ds < 0.02f) bad = true;
    }
    if (bad || (s[1] - s[0]).cross(s[2] - s[0]).norm() < 1e-4f) continue;
    Eigen::Isometry3d T;
    if (!rigidFit(3, [&](int i) { return s[i]; }, [&](int i) { return t[i]; }, T)) continue;
    const int cnt = countInliers(T, nullptr);
    if (cnt > best) { best = cnt; bestT = T; }
  }
  if (best < p.min_inliers) return out;
  // Refit on the inliers twice (the inlier set grows with the better fit).
  Eigen::Isometry3d T = bestT;
  for (int rep = 0; rep < 2; ++rep) {
    std::vector<Match> in;
    countInliers(T, &in);
    Eigen::Isometry3d T2;
    if (in.size() < 3 ||
        !rigidFit(static_cast<int>(in.size()), [&](int i) { return src.kp3[in[i].s]; },
                  [&](int i) { return tgt.kp3[in[i].t]; }, T2))
      break;
    T = T2;
  }
  out.inliers.clear();
  countInliers(T, &out.inliers);
  if (static_cast<int>(out.inliers.size()) < p.min_inliers) return out;
  out.ok = true;
  out.T = T;
  return out;
}

struct IcpOut {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int iterations = 0, dense_points = 0;
  double dense_rms = 0, feature_rms = 0, overlap = 0;
  bool converged = false, dense_used = false;
};

// Lines (3)-(6): Gauss-Newton on alpha * feature + (1 - alpha) * dense point-to-plane error.
// Left update T <- exp(xi) T, xi = (dt, dw); residual derivatives: point-to-plane
// d r / d xi = [n_t, q x n_t]; feature d e / d xi = [I, -[q]_x].
IcpOut icp(const Frame& src, const Frame& tgt, const std::vector<Match>& feat,
           const Eigen::Isometry3d& T0, const RgbdOdometryParams& p) {
  IcpOut out;
  Eigen::Isometry3d T = T0;
  const double cos_max = std::cos(p.max_normal_angle_deg * M_PI / 180.0);
  const double alpha_feat = feat.size() >= 3 ? p.alpha : 0.0;
  const double base2 = p.ransac_inlier_m * p.ransac_inlier_m;
  const int L = static_cast<int>(src.levels.size());
  for (int l = L - 1; l >= 0; --l) {
    const Level& S = src.levels[l];
    const Level& D = tgt.levels[l];
    const int iters = p.icp_iterations.empty()
                          ? 0
                          : p.icp_iterations[std::min<size_t>(l, p.icp_iterations.size() - 1)];
    const int stride = std::max(1, p.dense_stride >> std::max(0, l - 1));  // levels 0, 1 strided
    const float maxd = float(p.max_correspondence_m * (1 << l));
    const float maxd2 = maxd * maxd;
    const float huber = float(p.huber_m);
    const float sigk = float(p.depth_sigma_k);
    // The source samples of this level with a normal, gathered once.
    static thread_local std::vector<Eigen::Vector3f> src_pts, src_nrm;  // kept: no page faults
    src_pts.clear();
    src_nrm.clear();
    for (int r = 0; r < S.h; r += stride)
      for (int c = 0; c < S.w; c += stride) {
        const size_t si = static_cast<size_t>(r) * S.w + c;
        if (std::isnan(S.n[si].x())) continue;
        src_pts.push_back(S.v[si]);
        src_nrm.push_back(S.n[si]);
      }
    for (int it = 0; it < iters; ++it) {
      const Eigen::Matrix3f R = T.linear().cast<float>();
      const Eigen::Vector3f t = T.translation().cast<float>();
      // Dense term (line (4): projective association).
      Eigen::Matrix<double, 6, 6> Hd = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> bd = Eigen::Matrix<double, 6, 1>::Zero();
      double sq = 0;
      int nd = 0, nvalid = 0;
      const float fx = D.fx, fy = D.fy, cx = D.cx + 0.5f, cy = D.cy + 0.5f;
      const float wmax = float(D.w), hmax = float(D.h);
      const size_t ns_total = src_pts.size();
      for (size_t row0 = 0; row0 < ns_total; row0 += 256) {
        // Upper triangle of J J^T (21) and J r (6), float per block of 256, double across blocks.
        float a[27] = {0};
        const size_t row1 = std::min(ns_total, row0 + 256);
        for (size_t si = row0; si < row1; ++si) {
          const Eigen::Vector3f q = R * src_pts[si] + t;
          if (q.z() <= 0) continue;
          const float iz = 1.f / q.z();
          const float uf = fx * q.x() * iz + cx, vf = fy * q.y() * iz + cy;  // +0.5: floor rounds
          if (!(uf >= 0 && vf >= 0 && uf < wmax && vf < hmax)) continue;
          const size_t ti = static_cast<size_t>(static_cast<int>(vf)) * D.w + static_cast<int>(uf);
          const Eigen::Vector3f& nt = D.n[ti];
          if (std::isnan(nt.x())) continue;
          const Eigen::Vector3f d = q - D.v[ti];
          if (d.squaredNorm() > maxd2) continue;
          if (nt.dot(R * src_nrm[si]) < cos_max) continue;
          const float res = nt.dot(d);
          const float ar = std::abs(res);
          const float sz = sigk * q.z() * q.z();
          const float hk = huber + 3 * sz;  // Huber threshold widened by the depth noise
          const float w = (ar <= hk ? 1.f : hk / ar) * (huber * huber / (huber * huber + sz * sz));
          const Eigen::Vector3f qn = q.cross(nt);
          const float J[6] = {nt.x(), nt.y(), nt.z(), qn.x(), qn.y(), qn.z()};
          int k = 0;
          for (int i = 0; i < 6; ++i) {
            const float wi = w * J[i];
            for (int j = i; j < 6; ++j) a[k++] += wi * J[j];
          }
          for (int i = 0; i < 6; ++i) a[21 + i] += w * res * J[i];
          sq += double(res) * res;
          ++nd;
        }
        int k = 0;
        for (int i = 0; i < 6; ++i)
          for (int j = i; j < 6; ++j) Hd(i, j) += a[k++];
        for (int i = 0; i < 6; ++i) bd(i) += a[21 + i];
      }
      nvalid = static_cast<int>(ns_total);
      Hd = Hd.selfadjointView<Eigen::Upper>();
      const bool dense_ok = nd >= p.min_dense_points;
      // Feature term (fixed RANSAC associations).
      Eigen::Matrix<double, 6, 6> Hf = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> bf = Eigen::Matrix<double, 6, 1>::Zero();
      double fsq = 0, wsum = 0;
      int nf = 0;
      if (alpha_feat > 0) {
        const Eigen::Matrix3d Rd = T.linear();
        const Eigen::Vector3d td = T.translation();
        for (const Match& m : feat) {
          const Eigen::Vector3d q = Rd * src.kp3[m.s].cast<double>() + td;
          const Eigen::Vector3d e = q - tgt.kp3[m.t].cast<double>();
          const double thr2 = featureThreshold2(tgt.kp3[m.t].z(), p);
          if (e.squaredNorm() > 9 * thr2) continue;
          const double wi = base2 / thr2;  // inverse noise variance, 1 where the depth is exact
          Eigen::Matrix<double, 3, 6> J;
          J.leftCols<3>().setIdentity();
          J(0, 3) = 0; J(0, 4) = q.z(); J(0, 5) = -q.y();  // -[q]_x
          J(1, 3) = -q.z(); J(1, 4) = 0; J(1, 5) = q.x();
          J(2, 3) = q.y(); J(2, 4) = -q.x(); J(2, 5) = 0;
          Hf += wi * J.transpose() * J;
          bf += wi * J.transpose() * e;
          fsq += e.squaredNorm();
          wsum += wi;
          ++nf;
        }
      }
      if (l == 0) {
        out.dense_points = nd;
        out.dense_rms = nd ? std::sqrt(sq / nd) : 0;
        out.overlap = nvalid ? double(nd) / nvalid : 0;
        out.feature_rms = nf ? std::sqrt(fsq / nf) : 0;
      }
      const double wf = nf >= 3 ? (dense_ok ? alpha_feat : 1.0) / wsum : 0.0;  // line (5) weights
      const double wd = dense_ok ? (nf >= 3 ? 1.0 - alpha_feat : 1.0) / nd : 0.0;
      if (wf == 0 && wd == 0) break;
      if (dense_ok) out.dense_used = true;
      Eigen::Matrix<double, 6, 6> H = wd * Hd + wf * Hf;
      // Levenberg damping: directions the data leave unconstrained (a single plane, no features)
      // stay at the starting pose instead of following noise.
      H.diagonal().array() += p.damping * H.trace() / 6;
      const Eigen::Matrix<double, 6, 1> b = wd * bd + wf * bf;
      const Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-b);
      if (!xi.allFinite()) break;
      Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();
      const Eigen::Vector3d w = xi.tail<3>();
      const double th = w.norm();
      if (th > 0) dT.linear() = Eigen::AngleAxisd(th, w / th).toRotationMatrix();
      dT.translation() = xi.head<3>();
      T = dT * T;
      T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
      ++out.iterations;
      // Line (6): the error no longer changes (the update is below the thresholds).
      if (xi.head<3>().norm() < p.converge_translation_m && th < p.converge_rotation_rad) {
        if (l == 0) out.converged = true;
        break;
      }
    }
  }
  out.T = T;
  return out;
}

RgbdPairResult alignFrames(const Frame& src, const Frame& tgt, const Eigen::Isometry3d& guess,
                           const RgbdOdometryParams& p) {
  RgbdPairResult res;
  Timer tm;
  res.features_source = src.features;
  res.features_target = tgt.features;
  const std::vector<Match> m = matchFeatures(src, tgt, p);
  res.matches = static_cast<int>(m.size());
  const RansacOut rs = ransac(src, tgt, m, p);
  res.ransac_ok = rs.ok;
  res.ransac_inliers = static_cast<int>(rs.inliers.size());
  res.ransac_ms = tm.lap();
  const IcpOut ic = icp(src, tgt, rs.ok ? rs.inliers : std::vector<Match>{}, rs.ok ? rs.T : guess, p);
  res.icp_ms = tm.lap();
  res.T_target_source = ic.T;
  res.icp_iterations = ic.iterations;
  res.dense_points = ic.dense_points;
  res.dense_rms_m = ic.dense_rms;
  res.feature_rms_m = ic.feature_rms;
  res.overlap = ic.overlap;
  res.converged = ic.converged;
  if (!rs.ok && !ic.dense_used) {
    res.status = Status::kFailed;
    res.message = "too few RANSAC inliers (" + std::to_string(res.ransac_inliers) + " of " +
                  std::to_string(res.matches) + " matches) and too few dense correspondences";
  } else {
    res.status = Status::kOk;
    if (!rs.ok) res.message = "too few RANSAC inliers: ICP started from the guess";
  }
  return res;
}

// Rotation part projected back onto SO(3): products of poses would otherwise lose
// orthonormality, and the constant-velocity feedback (motion = prev^-1 cur) amplifies it.
Eigen::Isometry3d orthonormalised(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  out.translation() = T.translation();
  return out;
}

double angleDeg(const Eigen::Isometry3d& T) {
  return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI;
}

}  // namespace

void RgbdOdometryParams::validate() const {
  checkSettings(settings(), *this, "rgbd odometry");
  // What one setting's range cannot say.
  require(harris_block % 2 == 1, "rgbd odometry: harris_block must be odd");
  require(min_depth_m < max_depth_m, "rgbd odometry: min_depth_m must be below max_depth_m");
}

const char* toString(RgbdOdometryResult::Tracking t) {
  switch (t) {
    case RgbdOdometryResult::Tracking::kFirst: return "first";
    case RgbdOdometryResult::Tracking::kOk: return "ok";
    case RgbdOdometryResult::Tracking::kMotionModel: return "motion model";
  }
  return "?";
}

RgbdPairResult alignRgbdPair(const cv::Mat& source_color, const cv::Mat& source_depth,
                             const cv::Mat& target_color, const cv::Mat& target_depth,
                             const PinholeIntrinsics& intrinsics, const Eigen::Isometry3d& guess,
                             const RgbdOdometryParams& params) {
  intrinsics.validate();
  params.validate();
  Timer total;
  Frame src, tgt;
  prepareFrame(source_color, source_depth, intrinsics, params, src);
  prepareFrame(target_color, target_depth, intrinsics, params, tgt);
  const double fm = total.ms();
  RgbdPairResult r = alignFrames(src, tgt, guess, params);
  r.features_ms = fm;
  r.total_ms = total.ms();
  return r;
}

struct PreparedRgbdFrame::Impl {
  Frame frame;
  double ms = 0;
};

PreparedRgbdFrame::PreparedRgbdFrame() : impl_(std::make_unique<Impl>()) {}
PreparedRgbdFrame::~PreparedRgbdFrame() = default;
PreparedRgbdFrame::PreparedRgbdFrame(PreparedRgbdFrame&&) noexcept = default;
PreparedRgbdFrame& PreparedRgbdFrame::operator=(PreparedRgbdFrame&&) noexcept = default;
int PreparedRgbdFrame::features() const { return impl_->frame.features; }
double PreparedRgbdFrame::ms() const { return impl_->ms; }

struct RgbdOdometry::Impl {
  PinholeIntrinsics K;
  RgbdOdometryParams p;
  bool has_kf = false;
  Frame kf;                // the keyframe (buffers swapped with the frames stepped, never freed)
  PreparedRgbdFrame cur;   // step(color, depth)'s own frame
  Eigen::Isometry3d T_world_kf = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_prev = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();
};

RgbdOdometry::RgbdOdometry(const PinholeIntrinsics& intrinsics, const RgbdOdometryParams& params)
    : impl_(std::make_unique<Impl>()) {
  intrinsics.validate();
  params.validate();
  impl_->K = intrinsics;
  impl_->p = params;
}

RgbdOdometry::~RgbdOdometry() = default;

void RgbdOdometry::reset() {
  const PinholeIntrinsics K = impl_->K;
  const RgbdOdometryParams p = impl_->p;
  impl_ = std::make_unique<Impl>();
  impl_->K = K;
  impl_->p = p;
}

const RgbdOdometryParams& RgbdOdometry::params() const { return impl_->p; }

void RgbdOdometry::prepare(const cv::Mat& color, const cv::Mat& depth, PreparedRgbdFrame& frame) const {
  Timer t;
  prepareFrame(color, depth, impl_->K, impl_->p, frame.impl_->frame);
  frame.impl_->ms = t.ms();
}

RgbdOdometryResult RgbdOdometry::step(const cv::Mat& color, const cv::Mat& depth) {
  prepare(color, depth, impl_->cur);
  return step(impl_->cur);
}

RgbdOdometryResult RgbdOdometry::step(PreparedRgbdFrame& frame) {
  Impl& s = *impl_;
  const RgbdOdometryParams& p = s.p;
  Timer total;
  RgbdOdometryResult res;
  Frame& cur = frame.impl_->frame;
  res.features_ms = frame.impl_->ms;
  res.features = cur.features;
  if (!s.has_kf) {
    std::swap(s.kf, cur);
    s.has_kf = true;
    s.T_world_kf = s.T_world_prev = Eigen::Isometry3d::Identity();
    s.last_motion = Eigen::Isometry3d::Identity();
    res.status = Status::kOk;
    res.tracking = RgbdOdometryResult::Tracking::kFirst;
    res.keyframe = true;
    res.converged = true;
    res.total_ms = res.features_ms + total.ms();
    return res;
  }
  // Motion-model prediction of the current pose relative to the keyframe.
  const Eigen::Isometry3d pred_prev_cur = p.constant_velocity ? s.last_motion : Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_kf_pred = s.T_world_kf.inverse() * s.T_world_prev * pred_prev_cur;
  const RgbdPairResult pr = alignFrames(cur, s.kf, T_kf_pred, p);
  res.ransac_ms = pr.ransac_ms;
  res.icp_ms = pr.icp_ms;
  res.matches = pr.matches;
  res.ransac_inliers = pr.ransac_inliers;
  res.icp_iterations = pr.icp_iterations;
  res.dense_points = pr.dense_points;
  res.dense_rms_m = pr.dense_rms_m;
  res.feature_rms_m = pr.feature_rms_m;
  res.overlap = pr.overlap;
  res.converged = pr.converged;
  res.status = Status::kOk;
  Eigen::Isometry3d T_kf_cur;
  const double jump = (pr.T_target_source.translation() - T_kf_pred.translation()).norm();
  if (pr.status == Status::kOk && jump > p.max_motion_m) {
    // A jump far beyond the prediction: a wrong RANSAC model or a diverged ICP.
    T_kf_cur = T_kf_pred;
    res.tracking = RgbdOdometryResult::Tracking::kMotionModel;
    res.converged = false;
    res.message = "alignment moved " + std::to_string(jump) + " m from the prediction: pose from the motion model";
  } else if (pr.status == Status::kOk) {
    T_kf_cur = pr.T_target_source;
    res.tracking = pr.ransac_ok ? RgbdOdometryResult::Tracking::kOk : RgbdOdometryResult::Tracking::kMotionModel;
    res.message = pr.message;
  } else {
    // Nothing constrains the pose: keep the prediction.
    T_kf_cur = T_kf_pred;
    res.tracking = RgbdOdometryResult::Tracking::kMotionModel;
    res.converged = false;
    res.message = pr.message + ": pose from the motion model";
  }
  T_kf_cur = orthonormalised(T_kf_cur);
  res.T_world_cam = orthonormalised(s.T_world_kf * T_kf_cur);
  res.T_prev_cur = orthonormalised(s.T_world_prev.inverse() * res.T_world_cam);
  s.last_motion = res.T_prev_cur;
  s.T_world_prev = res.T_world_cam;
  // Keyframe switch: moved or turned far enough from the keyframe, or too little overlap left.
  const bool has_structure = pr.status == Status::kOk && jump <= p.max_motion_m;
  const bool switch_kf = has_structure &&
                         (T_kf_cur.translation().norm() >= p.keyframe_translation_m ||
                          angleDeg(T_kf_cur) >= p.keyframe_rotation_deg ||
                          pr.overlap < p.keyframe_min_overlap);
  if (switch_kf) {
    std::swap(s.kf, cur);
    s.T_world_kf = res.T_world_cam;
    res.keyframe = true;
  }
  res.total_ms = res.features_ms + total.ms();  // prepare() + registration
  return res;
}

}  // namespace terramap
