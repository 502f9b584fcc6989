#include "terramap/vision/mask_refine.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

void MaskRefineParams::validate() const {
  require(decision_smoothing >= 1 && decision_smoothing <= 1023 && decision_smoothing % 2 == 1,
          "mask refinement: decision_smoothing must be odd and in [1, 1023]");
  require(max_hole_fraction >= 0 && max_hole_fraction <= 1,
          "mask refinement: max_hole_fraction must be in [0, 1]");
  require(horizon_margin >= 0 && std::isfinite(horizon_margin), "mask refinement: horizon_margin must be >= 0");
  if (use_horizon)
    require(std::isfinite(horizon[0]) && std::isfinite(horizon[1]) && std::isfinite(horizon[2]) &&
                std::hypot(horizon[0], horizon[1]) > 0,
            "mask refinement: the horizon line is not finite");
}

int scaledDecisionSmoothing(int width) {
  require(width > 0, "scaledDecisionSmoothing: width must be > 0");
  int n = int(std::lround(width / 32.0));
  if (n % 2 == 0) ++n;
  return std::clamp(n, 1, 1023);
}

MaskRefineResult refineGroundMask(const cv::Mat& decision, const MaskRefineParams& params,
                                  cv::Mat& mask, const std::vector<cv::Point>& support) {
  params.validate();
  require(!decision.empty() && decision.type() == CV_32F, "mask refinement needs a CV_32F decision map");
  Timer timer;
  MaskRefineResult r;
  cv::Mat smooth;
  if (params.decision_smoothing > 1)
    cv::blur(decision, smooth, cv::Size(params.decision_smoothing, params.decision_smoothing),
             cv::Point(-1, -1), cv::BORDER_REPLICATE);
  else
    smooth = decision;
  cv::Mat ground = smooth > 0.f;  // 255 / 0
  r.ground_before = size_t(cv::countNonZero(ground));
  if (params.use_horizon) {
    const double n = std::hypot(params.horizon[0], params.horizon[1]);
    const double a = params.horizon[0] / n, b = params.horizon[1] / n, c = params.horizon[2] / n;
    for (int y = 0; y < ground.rows; ++y) {
      uint8_t* g = ground.ptr<uint8_t>(y);
      for (int x = 0; x < ground.cols; ++x)
        if (g[x] && a * x + b * y + c < -params.horizon_margin) {
          g[x] = 0;
          ++r.above_horizon;
        }
    }
  }
  if (params.largest_region && r.ground_before > 0) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(ground, labels, stats, centroids, 4, CV_32S);
    r.regions = size_t(n - 1);
    int best = 1;
    for (int i = 2; i < n; ++i)
      if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
    std::vector<uint8_t> keep(size_t(n), 0);
    if (n > 1) keep[size_t(best)] = 1;
    if (params.min_support > 0) {
      std::vector<size_t> hits(size_t(n), 0);
      for (const cv::Point& p : support)
        if (p.x >= 0 && p.y >= 0 && p.x < labels.cols && p.y < labels.rows) ++hits[size_t(labels.at<int>(p))];
      for (int i = 1; i < n; ++i)
        if (hits[size_t(i)] >= params.min_support) keep[size_t(i)] = 1;
    }
    for (int i = 1; i < n; ++i) r.regions_kept += keep[size_t(i)];
    for (int y = 0; y < labels.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* g = ground.ptr<uint8_t>(y);
      for (int x = 0; x < labels.cols; ++x) g[x] = keep[size_t(l[x])] ? 255 : 0;
    }
    // Holes: non-ground regions that do not touch the image border.
    cv::Mat other = ground == 0, hl, hstats, hc;
    const int m = cv::connectedComponentsWithStats(other, hl, hstats, hc, 4, CV_32S);
    std::vector<uint8_t> fill(size_t(std::max(m, 1)), 0);
    const double max_area = params.max_hole_fraction * double(decision.total());
    for (int i = 1; i < m; ++i) {
      const int x = hstats.at<int>(i, cv::CC_STAT_LEFT), y = hstats.at<int>(i, cv::CC_STAT_TOP);
      const int w = hstats.at<int>(i, cv::CC_STAT_WIDTH), h = hstats.at<int>(i, cv::CC_STAT_HEIGHT);
      const bool border = x == 0 || y == 0 || x + w == decision.cols || y + h == decision.rows;
      if (!border && double(hstats.at<int>(i, cv::CC_STAT_AREA)) <= max_area) {
        fill[size_t(i)] = 1;
        ++r.holes_filled;
      }
    }
    if (r.holes_filled > 0)
      for (int y = 0; y < hl.rows; ++y) {
        const int* l = hl.ptr<int>(y);
        uint8_t* g = ground.ptr<uint8_t>(y);
        for (int x = 0; x < hl.cols; ++x)
          if (fill[size_t(l[x])]) g[x] = 255;
      }
  }
  mask = ground;
  r.ground_after = size_t(cv::countNonZero(mask));
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

}  // namespace terramap
