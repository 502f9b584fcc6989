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

/// One line of a label image (a column or a row: n pixels `step` apart) with the obstacle and
/// ground depths of its pixels: between two non-ground pixels at most `obstacle_gap` apart, all
/// becomes non-ground when no ground pixel lies between them nearer than the surface they span
/// (the farther of the two + sameSurface): a ground return farther than an obstacle's returns on
/// both sides was seen through it (its glass). With `same_depth` the two must also be one surface.
void bridgeObstacles(uint8_t* l, float* od, const float* gd, int n, int step, int obstacle_gap, bool same_depth) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  int last = -1;
  float ground_min = kNone;
  for (int i = 0; i < n; ++i) {
    const size_t k = size_t(i) * size_t(step);
    if (l[k] == 1) ground_min = std::min(ground_min, gd[k]);
    if (l[k] != 2) continue;
    if (last >= 0 && i - last > 1 && i - last <= obstacle_gap) {
      const size_t k0 = size_t(last) * size_t(step);
      const float near = std::min(od[k], od[k0]), far = std::max(od[k], od[k0]);
      const bool one_surface = !same_depth || far - near <= sameSurface(near, far);
      if (one_surface && (ground_min == kNone || ground_min > far + sameSurface(far, ground_min)))
        for (int j = last + 1; j < i; ++j) {
          l[size_t(j) * size_t(step)] = 2;
          od[size_t(j) * size_t(step)] = near;
        }
    }
    last = i;
    ground_min = kNone;
  }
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
  // Columns: obstacle gaps bridged, then the rings' gaps filled.
  for (int u = 0; u < W; ++u)
    bridgeObstacles(label.ptr<uint8_t>() + u, od.ptr<float>() + u, gd.ptr<float>() + u, H, W, obstacle_gap, false);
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
  for (int v = 0; v < H; ++v)
    bridgeObstacles(label.ptr<uint8_t>(v), od.ptr<float>(v), gd.ptr<float>(v), W, 1, obstacle_gap, true);
  return label;
}

TrainingSetParams scanLabelParams(const TrainingSetParams& training, double t1) {
  TrainingSetParams tp = training;
  tp.min_purity = 0;
  tp.tin.t1 = std::min(tp.tin.t1, t1);
  tp.tin.t2 = tp.tin.t1;
  tp.occlusion_radius = std::max(tp.occlusion_radius, tp.purity_radius);
  tp.ground_occluded_by_obstacles_only = true;
  return tp;
}

}  // namespace terramap
