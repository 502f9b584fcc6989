// The scan's own labels as an image: see scan_labels.hpp.
#include "terramap/vision/scan_labels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace terramap {

namespace {

/// Depth tolerance of two returns of one surface: 0.5 m + 10 % of the nearer.
float sameSurface(float a, float b) { return 0.5f + 0.1f * std::min(a, b); }

/// Whether the non-ground pixels at depths `a` and `b` bridge the gap between them: one surface
/// when `same_depth` asks for it, and no ground between them (`ground_min`, the nearest ground
/// depth between; infinity for none) nearer than the surface they span (the farther of the two +
/// sameSurface): a ground return farther than an obstacle's returns on both sides was seen
/// through it (its glass).
bool bridges(float a, float b, float ground_min, bool same_depth) {
  const float near = std::min(a, b), far = std::max(a, b);
  if (same_depth && far - near > sameSurface(near, far)) return false;
  return ground_min == std::numeric_limits<float>::infinity() || ground_min > far + sameSurface(far, ground_min);
}

}  // namespace

cv::Mat lidarLabelImage(const std::vector<TrainingPixel>& px, int r, int gap, int obstacle_gap, cv::Size size) {
  cv::Mat ground(size, CV_8UC1, cv::Scalar(0)), obstacle(size, CV_8UC1, cv::Scalar(0));
  constexpr float kNone = std::numeric_limits<float>::infinity();
  // The nearest non-ground and ground depth of each pixel.
  cv::Mat od(size, CV_32FC1, cv::Scalar(kNone)), gd(size, CV_32FC1, cv::Scalar(kNone));
  for (const TrainingPixel& p : px) {
    (p.label > 0 ? ground : obstacle).at<uint8_t>(p.v, p.u) = 255;
    float& d = (p.label > 0 ? gd : od).at<float>(p.v, p.u);
    d = std::min(d, p.depth);
  }
  if (r > 0) {
    const cv::Mat row = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 1));
    cv::dilate(ground, ground, row);
    cv::dilate(obstacle, obstacle, row);
    cv::erode(od, od, row, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(kNone));
    cv::erode(gd, gd, row, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(kNone));
  }
  // 0 none, 1 ground, 2 non-ground
  cv::Mat label(size, CV_8UC1, cv::Scalar(0));
  label.setTo(1, ground);
  label.setTo(2, obstacle);
  const int W = size.width, H = size.height;
  // Columns, row by row (the state of each column carried along): obstacle gaps bridged.
  {
    std::vector<int> last(size_t(W), -1);
    std::vector<float> ground_min(size_t(W), kNone);
    for (int v = 0; v < H; ++v) {
      uint8_t* l = label.ptr<uint8_t>(v);
      const float* o = od.ptr<float>(v);
      const float* g = gd.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        if (l[u] == 1) ground_min[size_t(u)] = std::min(ground_min[size_t(u)], g[u]);
        if (l[u] != 2) continue;
        const int v0 = last[size_t(u)];
        if (v0 >= 0 && v - v0 > 1 && v - v0 <= obstacle_gap && bridges(o[u], od.at<float>(v0, u), ground_min[size_t(u)], false)) {
          const float near = std::min(o[u], od.at<float>(v0, u));
          for (int y = v0 + 1; y < v; ++y) {
            label.at<uint8_t>(y, u) = 2;
            od.at<float>(y, u) = near;
          }
        }
        last[size_t(u)] = v;
        ground_min[size_t(u)] = kNone;
      }
    }
  }
  std::vector<int> last_v(size_t(W), -1);
  std::vector<uint8_t> last_l(size_t(W), 0);
  for (int v = 0; v < H; ++v) {
    const uint8_t* l = label.ptr<uint8_t>(v);
    for (int u = 0; u < W; ++u) {
      if (!l[u]) continue;
      const int v0 = last_v[size_t(u)];
      if (v0 >= 0 && v - v0 > 1 && v - v0 <= gap) {
        const uint8_t above = last_l[size_t(u)];
        const int mid = l[u] == above ? v : (v0 + v + 1) / 2;
        const float da = (above == 1 ? gd : od).at<float>(v0, u), db = (l[u] == 1 ? gd : od).at<float>(v, u);
        for (int y = v0 + 1; y < v; ++y) {
          const uint8_t lab = y < mid ? above : l[u];
          label.at<uint8_t>(y, u) = lab;
          (lab == 1 ? gd : od).at<float>(y, u) = y < mid ? da : db;
        }
      }
      last_v[size_t(u)] = v;
      last_l[size_t(u)] = l[u];
    }
  }
  // Rows: obstacle gaps of one surface bridged.
  for (int v = 0; v < H; ++v) {
    uint8_t* l = label.ptr<uint8_t>(v);
    float* o = od.ptr<float>(v);
    const float* g = gd.ptr<float>(v);
    int last = -1;
    float ground_min = kNone;
    for (int u = 0; u < W; ++u) {
      if (l[u] == 1) ground_min = std::min(ground_min, g[u]);
      if (l[u] != 2) continue;
      if (last >= 0 && u - last > 1 && u - last <= obstacle_gap && bridges(o[u], o[last], ground_min, true)) {
        const float near = std::min(o[u], o[last]);
        for (int x = last + 1; x < u; ++x) {
          l[x] = 2;
          o[x] = near;
        }
      }
      last = u;
      ground_min = kNone;
    }
  }
  return label;
}

TrainingSetParams scanLabelParams(const TrainingSetParams& training, double t1) {
  TrainingSetParams tp = training;
  tp.min_purity = 0;
  tp.tin.t1 = std::min(tp.tin.t1, t1);
  tp.tin.t2 = std::min(tp.tin.t2, 0.5 * tp.tin.t1);
  tp.occlusion_radius = std::max(tp.occlusion_radius, tp.purity_radius);
  tp.ground_occluded_by_obstacles_only = true;
  return tp;
}

}  // namespace terramap
