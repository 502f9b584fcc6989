// Training-set generation, Zhou et al. 2012 §6.1 (eq. 16 labels projected into the image with an
// occlusion test). See training_set.hpp.
#include "terramap/vision/training_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/visual_train_settings.hpp"

namespace terramap {

const Settings<TrainingSetParams>& TrainingSetParams::settings() {
  using P = TrainingSetParams;
  static const Settings<P> t = [] {
    const auto& d = trainingSetSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "occlusion_radius", [](auto& p) -> auto& { return p.occlusion_radius; }),
        setting::bound<P>(d, "occlusion_depth_margin", [](auto& p) -> auto& { return p.occlusion_depth_margin; }),
        setting::bound<P>(d, "ground_occluded_by_obstacles_only",
                          [](auto& p) -> auto& { return p.ground_occluded_by_obstacles_only; }),
        setting::bound<P>(d, "purity_radius", [](auto& p) -> auto& { return p.purity_radius; }),
        setting::bound<P>(d, "min_purity", [](auto& p) -> auto& { return p.min_purity; }),
    };
    require(v.size() == d.size(), "TrainingSetParams::settings: a described setting has no field");
    return v;
  }();
  return t;
}

void TrainingSetParams::validate() const {
  tin.validate();
  checkSettings(settings(), *this, "training set");
}

TrainingSetResult makeTrainingSet(const Scan& scan, const std::vector<float>& height_above_tin,
                                  const CameraModel& camera, const TrainingSetParams& params) {
  params.validate();
  require(height_above_tin.size() == scan.size(),
          "training set: " + std::to_string(height_above_tin.size()) + " heights, scan has " +
              std::to_string(scan.size()) + " points");
  Timer timer;
  TrainingSetResult out;
  const ProjectionResult proj = projectScan(scan, camera);  // validates the camera
  out.in_view = proj.size();
  if (proj.size() == 0) {
    out.status = Status::kFailed;
    out.message = "no LIDAR point in view";
    out.ms = timer.ms();
    return out;
  }

  const int W = camera.width, H = camera.height;
  // Pixel centres are at integer coordinates: round, and clamp the last half pixel at the
  // right / bottom border (projectScan keeps u in [0, W)).
  std::vector<int> pu(proj.size()), pv(proj.size());
  for (size_t k = 0; k < proj.size(); ++k) {
    pu[k] = std::clamp(static_cast<int>(std::lround(proj.pixel[k].x())), 0, W - 1);
    pv[k] = std::clamp(static_cast<int>(std::lround(proj.pixel[k].y())), 0, H - 1);
  }

  // Eq. (16) label of every in-view point (2 = no height).
  std::vector<int8_t> lab(proj.size());
  for (size_t k = 0; k < proj.size(); ++k) {
    const float h = height_above_tin[static_cast<size_t>(proj.point_index[k])];
    lab[k] = std::isnan(h) ? int8_t(2) : int8_t(tinThreeWay(h, params.tin));
  }

  // Depth buffer: minimum depth per pixel over every in-view point (and, for
  // ground_occluded_by_obstacles_only, over the non-ground points alone).
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const bool split = params.ground_occluded_by_obstacles_only;
  cv::Mat zbuf(H, W, CV_32F, cv::Scalar(kInf)), zbuf_n;
  if (split) zbuf_n = zbuf.clone();
  for (size_t k = 0; k < proj.size(); ++k) {
    float& z = zbuf.at<float>(pv[k], pu[k]);
    z = std::min(z, proj.depth[k]);
    if (split && lab[k] == -1) {
      float& zn = zbuf_n.at<float>(pv[k], pu[k]);
      zn = std::min(zn, proj.depth[k]);
    }
  }
  // Minimum over the (2r+1)^2 neighbourhood: erosion by a square is exactly that; pixels
  // outside the image count as +inf (no point there).
  const int r = params.occlusion_radius;
  cv::Mat zmin, zmin_n;
  if (r > 0) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
    cv::erode(zbuf, zmin, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(kInf));
    if (split) cv::erode(zbuf_n, zmin_n, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(kInf));
  } else {
    zmin = zbuf;
    zmin_n = zbuf_n;
  }
  // Purity: integral images of the counts of all, ground and non-ground points per pixel.
  const int pr = params.purity_radius;
  // (W + 1) x (H + 1) summed-area tables, row-major.
  std::vector<int> i_all, i_g, i_n;
  const size_t W1 = size_t(W) + 1;
  if (pr > 0) {
    i_all.assign(W1 * size_t(H + 1), 0);
    i_g = i_all;
    i_n = i_all;
    for (size_t k = 0; k < proj.size(); ++k) {
      const size_t at = size_t(pv[k] + 1) * W1 + size_t(pu[k] + 1);
      ++i_all[at];
      if (lab[k] == 1) ++i_g[at];
      if (lab[k] == -1) ++i_n[at];
    }
    for (std::vector<int>* t : {&i_all, &i_g, &i_n})
      for (size_t y = 1; y <= size_t(H); ++y)
        for (size_t x = 1; x <= size_t(W); ++x)
          (*t)[y * W1 + x] += (*t)[(y - 1) * W1 + x] + (*t)[y * W1 + x - 1] - (*t)[(y - 1) * W1 + x - 1];
  }
  auto boxSum = [&](const std::vector<int>& ii, int u, int v) {
    const size_t x0 = size_t(std::max(0, u - pr)), x1 = size_t(std::min(W, u + pr + 1));
    const size_t y0 = size_t(std::max(0, v - pr)), y1 = size_t(std::min(H, v + pr + 1));
    return ii[y1 * W1 + x1] - ii[y0 * W1 + x1] - ii[y1 * W1 + x0] + ii[y0 * W1 + x0];
  };

  const float margin = static_cast<float>(params.occlusion_depth_margin);
  out.pixels.reserve(proj.size());
  for (size_t k = 0; k < proj.size(); ++k) {
    const int32_t idx = proj.point_index[k];
    if (lab[k] == 2) {
      ++out.no_height;
      continue;
    }
    const int label = lab[k];
    if (label == 0) {
      ++out.uncertain;
      continue;
    }
    const float d = proj.depth[k];
    const cv::Mat& near = split && label > 0 ? zmin_n : zmin;
    if (d > near.at<float>(pv[k], pu[k]) + margin) {
      ++out.occluded;
      continue;
    }
    if (pr > 0) {
      const int all = boxSum(i_all, pu[k], pv[k]);
      const int same = boxSum(label > 0 ? i_g : i_n, pu[k], pv[k]);
      if (double(same) < params.min_purity * double(all)) {
        ++out.impure;
        continue;
      }
    }
    (label > 0 ? out.ground : out.non_ground)++;
    out.pixels.push_back(TrainingPixel{pu[k], pv[k], static_cast<int8_t>(label), d, idx});
  }
  out.status = Status::kOk;
  out.ms = timer.ms();
  return out;
}

cv::Mat drawTrainingOverlay(const cv::Mat& bgr, const std::vector<TrainingPixel>& pixels,
                            int radius) {
  require(!bgr.empty(), "training overlay: empty image");
  require(bgr.type() == CV_8UC3 || bgr.type() == CV_8UC1,
          "training overlay: image must be 8-bit BGR or grey (CV_8UC3 / CV_8UC1)");
  require(radius >= 0, "training overlay: radius must be >= 0, got " + std::to_string(radius));
  cv::Mat out;
  if (bgr.type() == CV_8UC1)
    cv::cvtColor(bgr, out, cv::COLOR_GRAY2BGR);
  else
    out = bgr.clone();
  // Farthest first, so the nearest point's colour ends on top (stable: ties keep input order).
  std::vector<size_t> order(pixels.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return pixels[a].depth > pixels[b].depth; });
  const cv::Scalar green(0, 255, 0), red(0, 0, 255);
  const cv::Rect bounds(0, 0, out.cols, out.rows);
  for (size_t i : order) {
    const TrainingPixel& p = pixels[i];
    if (p.label == 0) continue;
    const cv::Rect box = cv::Rect(p.u - radius, p.v - radius, 2 * radius + 1, 2 * radius + 1) & bounds;
    if (box.empty()) continue;
    out(box).setTo(p.label > 0 ? green : red);
  }
  return out;
}

}  // namespace terramap
