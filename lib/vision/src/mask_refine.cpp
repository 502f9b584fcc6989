#include "terramap/vision/mask_refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<MaskRefineParams>& MaskRefineParams::settings() {
  using P = MaskRefineParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("decision_smoothing", [](auto& p) -> auto& { return p.decision_smoothing; }, "px", range::closed(1, 1023),
                "box filter of the decision values before thresholding, odd (1 = none)"),
      setting::boolean<P>("largest_region", [](auto& p) -> auto& { return p.largest_region; },
                          "keep only the largest 4-connected ground region (paper sec. 7.1.1)"),
      number<P>("max_hole_fraction", [](auto& p) -> auto& { return p.max_hole_fraction; }, "", range::closed(0, 1),
                "fill enclosed non-ground holes up to this share of the image (1 = every hole, as the paper)"),
      number<P>("min_support", [](auto& p) -> auto& { return p.min_support; }, "", range::atLeast(0),
                "also keep every other ground region holding this many LIDAR ground pixels (0 = the largest only)"),
      number<P>("horizon_margin", [](auto& p) -> auto& { return p.horizon_margin; }, "px", range::atLeast(0),
                "with a horizon line: pixels farther than this beyond it are non-ground"),
  };
  return t;
}

void MaskRefineParams::validate() const {
  checkSettings(settings(), *this, "mask refinement");
  require(decision_smoothing % 2 == 1, "mask refinement: decision_smoothing must be odd");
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

namespace {

/// The 4-connected regions of a binary CV_8UC1 mask (0 / non-zero), both values, from its runs.
class RunRegions {
 public:
  static constexpr size_t kNone = size_t(-1);

  explicit RunRegions(const cv::Mat& m) : rows_(m.rows), cols_(m.cols), row_start_(size_t(m.rows) + 1, 0) {
    for (int y = 0; y < rows_; ++y) {
      const uint8_t* p = m.ptr<uint8_t>(y);
      row_start_[size_t(y)] = runs_.size();
      int x = 0;
      while (x < cols_) {
        const bool v = p[x] != 0;
        const int x0 = x;
        while (x < cols_ && (p[x] != 0) == v) ++x;
        runs_.push_back({x0, x, v});
      }
    }
    row_start_[size_t(rows_)] = runs_.size();
    parent_.resize(runs_.size());
    for (size_t i = 0; i < runs_.size(); ++i) parent_[i] = i;
    // A run joins the runs of the row above that share a column and its value.
    for (int y = 1; y < rows_; ++y) {
      size_t a = row_start_[size_t(y) - 1];
      const size_t a_end = row_start_[size_t(y)];
      for (size_t b = row_start_[size_t(y)]; b < row_start_[size_t(y) + 1]; ++b) {
        while (a < a_end && runs_[a].x1 <= runs_[b].x0) ++a;
        for (size_t k = a; k < a_end && runs_[k].x0 < runs_[b].x1; ++k)
          if (runs_[k].v == runs_[b].v) unite(k, b);
      }
    }
    // Regions numbered in raster order of their first pixel, as OpenCV numbers its labels.
    std::vector<size_t> id(runs_.size(), kNone);
    region_.resize(runs_.size());
    for (size_t i = 0; i < runs_.size(); ++i) {
      const size_t root = find(i);
      if (id[root] == kNone) {
        id[root] = area_.size();
        area_.push_back(0);
        value_.push_back(runs_[i].v);
        border_.push_back(0);
      }
      region_[i] = id[root];
    }
    for (int y = 0; y < rows_; ++y)
      for (size_t i = row_start_[size_t(y)]; i < row_start_[size_t(y) + 1]; ++i) {
        const size_t c = region_[i];
        area_[c] += size_t(runs_[i].x1 - runs_[i].x0);
        if (y == 0 || y == rows_ - 1 || runs_[i].x0 == 0 || runs_[i].x1 == cols_) border_[c] = 1;
      }
  }

  size_t regions() const { return area_.size(); }
  size_t area(size_t c) const { return area_[c]; }
  bool value(size_t c) const { return value_[c] != 0; }
  bool touchesBorder(size_t c) const { return border_[c] != 0; }
  size_t regionAt(int x, int y) const {
    const auto first = runs_.begin() + std::ptrdiff_t(row_start_[size_t(y)]);
    const auto last = runs_.begin() + std::ptrdiff_t(row_start_[size_t(y) + 1]);
    const auto it = std::upper_bound(first, last, x, [](int v, const Run& r) { return v < r.x0; }) - 1;
    return region_[size_t(it - runs_.begin())];
  }
  /// Rewrites m (the mask labelled): 255 where ground(region) is true, 0 elsewhere.
  template <class F>
  void paint(cv::Mat& m, F ground) const {
    for (int y = 0; y < rows_; ++y) {
      uint8_t* p = m.ptr<uint8_t>(y);
      for (size_t i = row_start_[size_t(y)]; i < row_start_[size_t(y) + 1]; ++i)
        std::memset(p + runs_[i].x0, ground(region_[i]) ? 255 : 0, size_t(runs_[i].x1 - runs_[i].x0));
    }
  }

 private:
  struct Run {
    int x0, x1;  // [x0, x1)
    bool v;
  };
  size_t find(size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(size_t a, size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

  int rows_, cols_;
  std::vector<Run> runs_;
  std::vector<size_t> row_start_, parent_, region_, area_;
  std::vector<uint8_t> value_, border_;
};

}  // namespace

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
    // The regions as runs: a mask of smooth blobs has a few runs a row, so labelling them is
    // some ten times faster than cv::connectedComponentsWithStats, which took two thirds of an
    // online step's self-evaluation (issue 21's 30 ms budget). Same 4-connectivity, same result.
    RunRegions g(ground);
    r.regions = 0;
    size_t best = RunRegions::kNone;
    for (size_t c = 0; c < g.regions(); ++c) {
      if (!g.value(c)) continue;
      ++r.regions;
      if (best == RunRegions::kNone || g.area(c) > g.area(best)) best = c;  // the first of ties
    }
    std::vector<uint8_t> keep(g.regions(), 0);
    if (best != RunRegions::kNone) keep[best] = 1;
    if (params.min_support > 0) {
      std::vector<size_t> hits(g.regions(), 0);
      for (const cv::Point& p : support)
        if (p.x >= 0 && p.y >= 0 && p.x < ground.cols && p.y < ground.rows) ++hits[g.regionAt(p.x, p.y)];
      for (size_t c = 0; c < g.regions(); ++c)
        if (g.value(c) && hits[c] >= params.min_support) keep[c] = 1;
    }
    for (size_t c = 0; c < g.regions(); ++c) r.regions_kept += keep[c];
    g.paint(ground, [&](size_t c) { return keep[c] != 0; });
    // Holes: non-ground regions that do not touch the image border.
    RunRegions h(ground);
    std::vector<uint8_t> fill(h.regions(), 0);
    const double max_area = params.max_hole_fraction * double(decision.total());
    for (size_t c = 0; c < h.regions(); ++c)
      if (!h.value(c) && !h.touchesBorder(c) && double(h.area(c)) <= max_area) {
        fill[c] = 1;
        ++r.holes_filled;
      }
    if (r.holes_filled > 0) h.paint(ground, [&](size_t c) { return h.value(c) || fill[c]; });
  }
  mask = ground;
  r.ground_after = size_t(cv::countNonZero(mask));
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

}  // namespace terramap
