// Yi, Song & Cho 2014 §3.1: moving objects by background subtraction with a mixture of adaptive
// Gaussians (their [14]; OpenCV's MOG2, Zivkovic 2004) whose shadow pixels (value 127) are not
// foreground, a morphological opening (speckle) and closing (an object's parts), then connected
// components with a size filter.
#include "terramap/observe/motion.hpp"
#include "terramap/observe/observe_settings.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

namespace {

/// MOG2's value of a shadow pixel in its mask; foreground is 255, background 0.
constexpr int kShadowValue = 127;

cv::Mat disk(int radius) {
  if (radius <= 0) return {};
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace

const Settings<MotionParams>& motionSettings() {
  using P = MotionParams;
  static const Settings<P> t = [] {
    const auto& d = motionSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "scale", [](auto& p) -> auto& { return p.scale; }),
        setting::bound<P>(d, "history", [](auto& p) -> auto& { return p.history; }),
        setting::bound<P>(d, "var_threshold", [](auto& p) -> auto& { return p.var_threshold; }),
        setting::bound<P>(d, "detect_shadows", [](auto& p) -> auto& { return p.detect_shadows; }),
        setting::bound<P>(d, "shadow_threshold", [](auto& p) -> auto& { return p.shadow_threshold; }),
        setting::bound<P>(d, "learning_rate", [](auto& p) -> auto& { return p.learning_rate; }),
        setting::bound<P>(d, "open_radius", [](auto& p) -> auto& { return p.open_radius; }),
        setting::bound<P>(d, "close_radius", [](auto& p) -> auto& { return p.close_radius; }),
        setting::bound<P>(d, "min_area", [](auto& p) -> auto& { return p.min_area; }),
        setting::bound<P>(d, "max_box_fraction", [](auto& p) -> auto& { return p.max_box_fraction; }),
        setting::bound<P>(d, "min_fill", [](auto& p) -> auto& { return p.min_fill; }),
        setting::bound<P>(d, "warmup", [](auto& p) -> auto& { return p.warmup; }),
    };
    require(v.size() == d.size(), "motionSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void MotionParams::validate() const {
  checkSettings(motionSettings(), *this);  // each setting's range, from its description
}

struct MotionDetector::Impl {
  MotionParams p;
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog;
  cv::Mat open_kernel, close_kernel;
  cv::Size size;        // full-resolution frame size (empty before the first frame)
  cv::Size small_size;  // detection-scale size
  int frames = 0;
  cv::Mat small, raw, fg, tmp, labels, stats, centroids;
  // Full-resolution background when detecting at a smaller scale (MOG2's own image would be the
  // upsampled small one, its texture blurred away): every pixel keeps its value of the last frame
  // in which MOG2 saw neither foreground nor shadow there or nearby (still_small eroded). A real
  // sample, not a mean, so that its noise and texture are those of the frames.
  cv::Mat bg_last;            // CV_8UC3
  cv::Mat still_small, still, erode_kernel;
  void updateBackground(const cv::Mat& bgr8);
};

void MotionDetector::Impl::updateBackground(const cv::Mat& bgr8) {
  if (bg_last.empty()) {
    bg_last = bgr8.clone();  // every pixel takes the first frame; afterwards only the still ones
    erode_kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
    return;
  }
  cv::compare(raw, 0, still_small, cv::CMP_EQ);
  cv::erode(still_small, still_small, erode_kernel);
  cv::resize(still_small, still, size, 0, 0, cv::INTER_NEAREST);
  bgr8.copyTo(bg_last, still);
}

MotionDetector::MotionDetector(const MotionParams& params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->p = params;
  impl_->mog = cv::createBackgroundSubtractorMOG2(params.history, params.var_threshold, params.detect_shadows);
  impl_->mog->setShadowValue(kShadowValue);
  impl_->mog->setShadowThreshold(params.shadow_threshold);
  impl_->open_kernel = disk(params.open_radius);
  impl_->close_kernel = disk(params.close_radius);
}

MotionDetector::~MotionDetector() = default;
MotionDetector::MotionDetector(MotionDetector&&) noexcept = default;
MotionDetector& MotionDetector::operator=(MotionDetector&&) noexcept = default;

std::vector<Blob> MotionDetector::detect(const cv::Mat& bgr8, MotionResult* result) {
  Impl& m = *impl_;
  const int frame = m.frames;
  const std::string where = "motion: frame " + std::to_string(frame) + ": ";
  require(!bgr8.empty(), where + "empty image");
  require(bgr8.type() == CV_8UC3, where + "the image must be 8-bit BGR (CV_8UC3)");
  if (m.size.empty()) {
    m.size = bgr8.size();
    m.small_size = m.p.scale < 1
                       ? cv::Size(std::max(1, int(std::lround(m.size.width * m.p.scale))),
                                  std::max(1, int(std::lround(m.size.height * m.p.scale))))
                       : m.size;
  }
  require(bgr8.size() == m.size, where + "size " + std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) +
                                     " differs from the first frame's " + std::to_string(m.size.width) + "x" +
                                     std::to_string(m.size.height));
  MotionResult r;
  r.frame = frame;
  Timer total, t;

  // Background subtraction on the detection-scale image.
  const cv::Mat* in = &bgr8;
  if (m.small_size != m.size) {
    cv::resize(bgr8, m.small, m.small_size, 0, 0, cv::INTER_AREA);
    in = &m.small;
  }
  m.mog->apply(*in, m.raw, m.p.learning_rate);
  if (m.small_size != m.size) m.updateBackground(bgr8);
  ++m.frames;
  r.shadow_pixels = size_t(cv::countNonZero(m.raw == kShadowValue));
  cv::threshold(m.raw, m.fg, kShadowValue, 255, cv::THRESH_BINARY);  // shadow 127 -> 0, foreground 255
  r.subtract_ms = t.ms();

  // Opening removes speckle, closing joins an object's parts.
  t = Timer();
  if (!m.open_kernel.empty()) {
    cv::morphologyEx(m.fg, m.tmp, cv::MORPH_OPEN, m.open_kernel);
    std::swap(m.fg, m.tmp);
  }
  if (!m.close_kernel.empty()) {
    cv::morphologyEx(m.fg, m.tmp, cv::MORPH_CLOSE, m.close_kernel);
    std::swap(m.fg, m.tmp);
  }
  r.foreground_pixels = size_t(cv::countNonZero(m.fg));
  r.morphology_ms = t.ms();

  std::vector<Blob> blobs;
  r.warming_up = frame < m.p.warmup;
  if (!r.warming_up && r.foreground_pixels > 0) {
    t = Timer();
    const int n = cv::connectedComponentsWithStats(m.fg, m.labels, m.stats, m.centroids, 8, CV_32S);
    r.components = size_t(std::max(0, n - 1));
    const double sx = double(m.size.width) / m.small_size.width, sy = double(m.size.height) / m.small_size.height;
    const double max_box = m.p.max_box_fraction * double(m.size.area());
    for (int i = 1; i < n; ++i) {
      const int* s = m.stats.ptr<int>(i);
      const double area = double(s[cv::CC_STAT_AREA]) * sx * sy;
      if (area < m.p.min_area) {
        ++r.rejected_small;
        continue;
      }
      // The detection-scale box mapped back to full-resolution pixels (covering it), clipped.
      const int x0 = std::max(0, int(std::floor(s[cv::CC_STAT_LEFT] * sx)));
      const int y0 = std::max(0, int(std::floor(s[cv::CC_STAT_TOP] * sy)));
      const int x1 = std::min(m.size.width, int(std::ceil((s[cv::CC_STAT_LEFT] + s[cv::CC_STAT_WIDTH]) * sx)));
      const int y1 = std::min(m.size.height, int(std::ceil((s[cv::CC_STAT_TOP] + s[cv::CC_STAT_HEIGHT]) * sy)));
      const cv::Rect box(x0, y0, x1 - x0, y1 - y0);
      if (double(box.area()) > max_box) {
        ++r.rejected_large;
        continue;
      }
      const double fill = double(s[cv::CC_STAT_AREA]) / double(s[cv::CC_STAT_WIDTH] * s[cv::CC_STAT_HEIGHT]);
      if (fill < m.p.min_fill) {
        ++r.rejected_thin;
        continue;
      }
      Blob b;
      b.box = box;
      b.area = area;
      const double* c = m.centroids.ptr<double>(i);
      b.centroid = cv::Point2f(float((c[0] + 0.5) * sx - 0.5), float((c[1] + 0.5) * sy - 0.5));
      b.fill = fill;
      blobs.push_back(b);
    }
    r.blobs = blobs.size();
    r.components_ms = t.ms();
  }
  r.total_ms = total.ms();
  r.status = Status::kOk;
  if (result) *result = r;
  return blobs;
}

const cv::Mat& MotionDetector::foreground() const { return impl_->fg; }

cv::Mat MotionDetector::backgroundImage() const {
  if (impl_->frames == 0) return {};
  cv::Mat bg;
  if (!impl_->bg_last.empty()) bg = impl_->bg_last.clone();
  else impl_->mog->getBackgroundImage(bg);
  return bg;
}

const MotionParams& MotionDetector::params() const { return impl_->p; }

int MotionDetector::frames() const { return impl_->frames; }

}  // namespace terramap
