#pragma once
// Binary ground / non-ground metrics (ISPRS filter-test Type I / II errors included).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace terramap {

struct BinaryMetrics {
  size_t tp = 0, fp = 0, tn = 0, fn = 0;
  size_t ignored = 0;  ///< points left out (truth ignored, e.g. void)
  size_t total() const { return tp + fp + tn + fn; }
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 0.0; }
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 0.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  double accuracy() const { return total() ? double(tp + tn) / double(total()) : 0.0; }
  /// Type I: ground rejected / all ground. Type II: non-ground accepted / all non-ground.
  double typeI() const { return tp + fn ? double(fn) / double(tp + fn) : 0.0; }
  double typeII() const { return tn + fp ? double(fp) / double(tn + fp) : 0.0; }
  double totalError() const { return total() ? double(fn + fp) / double(total()) : 0.0; }
  /// Intersection over union of the ground class: tp / (tp + fp + fn).
  double iou() const { return tp + fp + fn ? double(tp) / double(tp + fp + fn) : 0.0; }
  /// Intersection over union of the non-ground class: tn / (tn + fn + fp).
  double nonGroundIou() const { return tn + fp + fn ? double(tn) / double(tn + fp + fn) : 0.0; }
  /// Mean IoU: the mean of the ground and the non-ground IoU, over the classes whose union is not
  /// empty (a truth and a prediction both all ground score 1, not 0.5); 0 when nothing counts.
  /// Unlike accuracy(), a horizon line cannot reach a high mIoU by calling the big ground region
  /// ground: every obstacle pixel below it costs the non-ground IoU.
  double miou() const {
    const bool g = tp + fp + fn > 0, n = tn + fp + fn > 0;
    return g && n ? 0.5 * (iou() + nonGroundIou()) : g ? iou() : n ? nonGroundIou() : 0.0;
  }
  /// Share of the counted pixels the prediction calls ground, and the truth's ground share.
  double predictedGroundShare() const { return total() ? double(tp + fp) / double(total()) : 0.0; }
  double truthGroundShare() const { return total() ? double(tp + fn) / double(total()) : 0.0; }
};

/// An 8-bit image as plain memory, row y at data + y * stride (e.g. a cv::Mat's data and step):
/// the metrics below take no OpenCV type.
struct ByteImage {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t stride = 0;  ///< bytes from one row's start to the next's, >= width
};

/// Pixel metrics of a ground mask against pixel truth. mask: ground where > 127 (the 255 masks of
/// the camera commands), else non-ground. truth: 1 ground, 0 non-ground, any other value ignored
/// (counted in `ignored`). Throws terramap::Error when the sizes differ, a size is negative, the
/// data is null for a non-empty image or a stride is below the width.
BinaryMetrics maskMetrics(const ByteImage& mask, const ByteImage& truth);

/// The best-row oracle: of the height + 1 masks "every pixel at row >= r is ground, every pixel
/// above it non-ground" (r = 0: all ground, r = height: none), the one of the highest mIoU against
/// the truth. The baseline a ground classifier must beat: a horizon line chosen with the truth.
struct BestRowResult {
  int row = -1;            ///< r in [0, height]; the smallest of equal mIoUs; -1: nothing counted
  BinaryMetrics metrics;   ///< of that mask (miou(), accuracy(), iou() ...)
};

/// truth as maskMetrics's (1 ground, 0 non-ground, others ignored). O(width x height): the
/// ground and non-ground counts of each row, then one pass over the rows with running sums.
/// Throws as maskMetrics on a bad image.
BestRowResult bestRowOracle(const ByteImage& truth);

/// One operating point of a ROC curve: predicting positive when score > threshold.
struct RocPoint {
  double threshold = 0, fpr = 0, tpr = 0;
};

struct RocCurve {
  std::vector<RocPoint> points;  ///< from (0, 0) (threshold +inf) to (1, 1) (threshold -inf)
  double auc = 0;                ///< area under the curve (trapezoids over every distinct score)
  size_t positives = 0, negatives = 0;
};

/// ROC of scores (higher = more positive) against labels (> 0 positive, else negative). The
/// area is exact (every distinct score is a step; ties make a diagonal segment); `points` keeps
/// at most max_points of the steps, evenly spread, plus both ends. Throws terramap::Error when
/// the sizes differ, a score is NaN, or either class is absent.
RocCurve rocCurve(const std::vector<float>& scores, const std::vector<int8_t>& labels,
                  size_t max_points = 200);

/// Truth values: 1 ground, 0 non-ground, anything else ignored. Predictions: 1 ground, any
/// other value (0 non-ground, 2 not classified) counts as not ground. Throws terramap::Error
/// when the sizes differ.
BinaryMetrics binaryMetrics(const std::vector<uint32_t>& pred, const std::vector<uint32_t>& truth);

/// Truth mapping for class-id labels: 1 if the class is in `ground`, 2 (ignored) if in
/// `ignore`, else 0.
std::vector<uint32_t> groundTruthFromClasses(const std::vector<uint32_t>& classes,
                                             const std::vector<uint32_t>& ground,
                                             const std::vector<uint32_t>& ignore);

}  // namespace terramap
