#pragma once
// Moving objects seen by a still camera (Yi, Song & Cho 2014 §3.1): OpenCV's mixture-of-Gaussians
// background subtraction (MOG2, Zivkovic 2004) with its shadow detection (shadow pixels are not
// foreground, so a shadow never becomes an object's feet), a morphological opening (off by
// default) and closing, then connected components with a size and fill filter. Detection may
// run on a reduced image (scale); boxes are given in full-resolution pixels. One thread.
#include <cstddef>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

struct MotionParams {
  /// Detection image scale: frames are resized by this factor before MOG2 (speed; boxes are
  /// mapped back to full resolution); (0, 1].
  double scale = 0.5;
  int history = 500;             ///< MOG2 history (frames); [1, 100000]
  double var_threshold = 16.0;   ///< MOG2 squared Mahalanobis threshold; (0, 1000]
  bool detect_shadows = true;    ///< MOG2 shadow detection; shadows are not foreground
  /// MOG2 tau: a shadow is at least this bright relative to the background; (0, 1). OpenCV's 0.5
  /// leaves the darkest cast shadows of the simulated street as blobs beside their walkers; 0.4
  /// removes them; PETS 2009 tracks are about the same with either.
  double shadow_threshold = 0.4;
  double learning_rate = -1.0;   ///< MOG2 learning rate; -1 = automatic (1 / history); [-1, 1]
  /// Opening radius (detection-scale pixels) removing speckle; [0, 10]. 0 (off): at scale 0.5 an
  /// opening erases distant walkers (a few pixels wide) of the simulated street (person recall
  /// 0.23 with radius 1 against 0.65 without); speckle is left to min_area and min_fill.
  int open_radius = 0;
  /// Closing radius (detection-scale pixels) joining an object's parts; [0, 20]. 2 at scale 0.5
  /// keeps PETS 2009 walkers whole (dark jacket and legs over grey asphalt) without joining most
  /// neighbours.
  int close_radius = 2;
  /// Smallest blob (full-resolution pixels of foreground); [1, 1e7].
  double min_area = 150.0;
  /// Largest blob box as a share of the image (a global light change is not an object); (0, 1].
  double max_box_fraction = 0.25;
  /// Smallest share of its box a blob's foreground fills (a swaying tape or wire is a thin
  /// slanted line with a large, nearly empty box; a walker fills about half of it); [0, 1].
  double min_fill = 0.3;
  /// Frames before detection starts (the background model settles); no blobs are returned for
  /// frames 0 .. warmup-1; [0, 100000].
  int warmup = 20;
  void validate() const;
};

/// MotionParams' settings (observe_settings.hpp) bound to their fields; validate() reads them.
const Settings<MotionParams>& motionSettings();

/// One moving object in one frame.
struct Blob {
  cv::Rect box;            ///< full-resolution pixels, inside the image
  double area = 0;         ///< foreground pixels (full-resolution units)
  cv::Point2f centroid;    ///< of the foreground pixels (full resolution)
  double fill = 0;         ///< area / box area, 0..1
};

struct MotionResult {
  Status status = Status::kNotRun;
  int frame = -1;                      ///< frames given so far - 1
  bool warming_up = false;             ///< frame < warmup: no blobs
  size_t foreground_pixels = 0;        ///< detection-scale pixels after clean-up
  size_t shadow_pixels = 0;            ///< detection-scale pixels MOG2 marked shadow
  size_t components = 0, blobs = 0, rejected_small = 0, rejected_large = 0, rejected_thin = 0;
  double subtract_ms = 0, morphology_ms = 0, components_ms = 0, total_ms = 0;
};

class MotionDetector {
 public:
  /// Throws terramap::Error on invalid params.
  explicit MotionDetector(const MotionParams& params = {});
  ~MotionDetector();
  MotionDetector(MotionDetector&&) noexcept;
  MotionDetector& operator=(MotionDetector&&) noexcept;
  /// Feeds the next frame (CV_8UC3 BGR, the same size every call) and returns its blobs.
  /// Throws terramap::Error on an empty, non-CV_8UC3 or differently sized frame.
  std::vector<Blob> detect(const cv::Mat& bgr8, MotionResult* result = nullptr);
  /// The cleaned foreground mask of the last frame (CV_8UC1 0/255, detection scale).
  const cv::Mat& foreground() const;
  /// The scene without its movers (CV_8UC3, full resolution). At scale 1 MOG2's background
  /// image; at a smaller scale every pixel's value in the last full-resolution frame where MOG2 saw
  /// neither foreground nor shadow there or nearby (MOG2's own image would be the small one
  /// upsampled, its texture blurred away, and a mean would be smoother than any frame: eq. 8's
  /// edge histogram would differ from the frames'). Empty before
  /// the first frame.
  cv::Mat backgroundImage() const;
  const MotionParams& params() const;
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap
