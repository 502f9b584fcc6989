#pragma once
// Dense per-pixel prediction of a VisualModel at full resolution.
//
// Exact prediction evaluates the RBF sum over every support vector at every pixel:
// pixels x support vectors kernel evaluations (about 10 s for a 1920x1200 image with 700
// support vectors). The fast mode tabulates the decision function once per model on a
// rectilinear grid over the standardised selected features (cells_per_dim cells a dimension,
// spanning the support vectors plus a pad; vertices half uniformly spaced, half at the support
// vectors' quantiles). The kernel factorises over dimensions, so the table is built one
// dimension at a time, dropping negligible terms. Each pixel is read from the grid by simplex
// (Kuhn) interpolation: the enclosing cell is cut into D! simplices and the value is the
// barycentric blend of its simplex's D + 1 vertices (6 table reads for 5 features).
// Pixels outside the grid are clamped onto it (or, with outside_exact, evaluated exactly);
// pixels whose interpolated value lies within `margin` of zero are evaluated exactly
// (a vectorised float RBF sum). margin = margin_scale x the largest |interpolated - exact|
// measured at probe points (every support vector and jittered copies) when the table is built;
// the default 0 trusts the table everywhere. The benchmark reports the agreement with exact
// prediction.
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/vision/float_rbf.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "terramap/vision/visual_classifier.hpp"

namespace terramap {

struct DenseClassifierParams {
  enum class Mode { kFast, kExact };
  Mode mode = Mode::kFast;
  /// Grid cells per standardised dimension, [2, 64] (vertices half uniformly spaced, half at
  /// the support vectors' quantiles); lowered automatically so the table keeps
  /// at most max_table_entries vertices (5 features: 12 cells, 13^5 = 371 k vertices, 1.5 MB).
  int cells_per_dim = 12;
  size_t max_table_entries = 4000000;
  /// Grid pad beyond the support vectors' range, in standardised units; >= 0.
  double pad = 0.5;
  /// Exact re-evaluation band: |interpolated| <= margin_scale * measured max error; >= 0
  /// (0 = never re-evaluate, pure table).
  double margin_scale = 0.0;
  /// Pixels outside the grid: exact (true) or clamped onto the grid's boundary (false).
  bool outside_exact = false;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<DenseClassifierParams>& settings();
  void validate() const;
};

struct DenseResult {
  Status status = Status::kNotRun;
  size_t pixels = 0, ground = 0;
  size_t exact_pixels = 0;  ///< evaluated exactly (all of them in exact mode)
  double features_ms = 0, predict_ms = 0, total_ms = 0;
};

class DenseClassifier {
 public:
  /// Builds the table for `model` (fast mode); throws terramap::Error on invalid params or an
  /// untrained / non-RBF model.
  DenseClassifier(const VisualModel& model, const DenseClassifierParams& params = {});

  /// Classifies every pixel of a CV_8UC3 BGR image: `mask` becomes CV_8UC1 of the image's size,
  /// 255 ground, 0 non-ground. When `decision` is given it receives the CV_32F decision values
  /// (> 0 ground). Buffers are reused between calls. Throws terramap::Error on an empty or
  /// non-CV_8UC3 image.
  DenseResult classify(const cv::Mat& bgr8, cv::Mat& mask, cv::Mat* decision = nullptr);

  /// Decision values of the feature maps already computed (CV_32F, one per selected feature,
  /// SVM column order), written into `decision` (CV_32F). Returns the exactly evaluated count.
  size_t predictMaps(const std::vector<cv::Mat>& selected_maps, cv::Mat& decision) const;

  int cellsPerDim() const { return cells_; }
  size_t tableEntries() const { return table_.size(); }
  double margin() const { return margin_; }
  double maxTableError() const { return max_error_; }
  /// 99th percentile of the probe errors.
  double p99TableError() const { return p99_error_; }
  double buildMs() const { return build_ms_; }

 public:
  static constexpr size_t kLut = 4096;  ///< cell-lookup bins per dimension

 private:
  struct TableView;
  TableView tableView() const;
  double interpolate(const float* z) const;  // z: standardised features, inside the grid
  double exact(const float* raw) const;
  template <int N>
  size_t predictTable(const std::vector<cv::Mat>& maps, cv::Mat& decision) const;

  VisualModel model_;
  DenseClassifierParams params_;
  int dims_ = 0, cells_ = 0;
  FloatRbfSvm rbf_;                   // fast mode: float decision, standardisation z_d = raw_d * a_d + b_d
  std::vector<float> edges_;          // D x (cells + 1) vertex positions (standardised)
  std::vector<float> inv_width_;      // D x cells
  std::vector<uint8_t> lut_;          // D x kLut: cell of each lookup bin
  std::vector<float> lut_lo_, lut_scale_;
  std::vector<size_t> stride_;
  std::vector<float> table_;
  double margin_ = 0, max_error_ = 0, p99_error_ = 0, build_ms_ = 0;
  VisualFeatureMask enabled_{};
  std::vector<cv::Mat> maps_;         // reused feature buffers
  std::vector<cv::Mat> selected_;
  cv::Mat decision_;                  // reused when the caller does not ask for the decisions
};

/// A visual model applied to an image as `terramap visual-classify` applies it (the Python module's
/// VisualModel.classify too): the dense classifier with `dense`, then, when `refine`, the mask
/// refined with the decision box scaled to the image width (scaledDecisionSmoothing; no LIDAR
/// support), so that the model on its own image gives selfsup's mask_raw unrefined.
struct ImageClassifyParams {
  DenseClassifierParams dense;
  bool refine = true;
};

struct ImageClassifyResult {
  DenseResult dense;
  MaskRefineParams refine_params;  ///< the refinement's settings (scaled to the image), used when refined
  MaskRefineResult refine;         ///< status kNotRun when not refined
  double table_ms = 0;             ///< building the dense classifier
};

/// `mask`: CV_8UC1, 255 ground. Throws terramap::Error as DenseClassifier and refineGroundMask do.
ImageClassifyResult classifyImage(const VisualModel& model, const cv::Mat& bgr8, const ImageClassifyParams& params,
                                  cv::Mat& mask);

}  // namespace terramap
