#pragma once
// The LIDAR ground pipeline (Zhou et al. 2012 §5 and §6.1): column minima -> f1..f8 -> linear
// SVM -> ground seeds -> Delaunay TIN -> every point labelled by its height above the TIN.
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/column_grid.hpp"
#include "terramap/geometry/ground_features.hpp"
#include "terramap/geometry/smrf.hpp"
#include "terramap/geometry/tin.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {

/// The up axis of a cloud (a terramap addition). The pipeline works with z up; a cloud whose up
/// is another axis, e.g. a depth camera's frame (x right, y down, z forward: -y up), is turned
/// into z-up by upRotation() before anything else. The labels stay in input order.
enum class UpAxis { kPlusX, kPlusY, kPlusZ, kMinusX, kMinusY, kMinusZ };
const char* toString(UpAxis up);  ///< "x", "y", "z", "-x", "-y", "-z"
/// The proper rotation (a signed permutation of the axes, determinant +1) R with R * up = +z.
/// Its transpose takes z-up coordinates back to the cloud's.
Eigen::Matrix3f upRotation(UpAxis up);

/// Every setting of the ground pipeline. A model file stores the values it was trained with.
struct GroundParams {
  ColumnGridParams grid;
  GroundFeatureParams features;
  /// A point at most this far above the TIN is ground (m); valid [0, 10].
  double ground_above = 0.3;
  /// Slope allowance (a terramap addition): the upper limit grows by this much per unit
  /// gradient of the TIN triangle under the point (m; 0 = a flat limit); valid [0, 10].
  double ground_above_slope = 0.0;
  /// A point at most this far below the TIN is ground (m); deeper points are non-ground
  /// (low outliers); valid [0, 100].
  double ground_below = 0.5;
  /// Outside the TIN's convex hull a point is judged against its nearest TIN vertex when that
  /// vertex is within this x-y distance (m), else it is "not classified" (2); valid [0, 1e4].
  double hull_max_dist = 5.0;
  /// SVM decision value above which a column minimum becomes a ground seed; any finite value.
  double decision_threshold = 0.0;
  /// Seed consistency check (a project addition, not in the paper): a seed is dropped when some
  /// other seed within `seed_radius` (m) lies below it by more than
  /// tan(seed_max_slope) * distance + seed_tolerance. Catches canopy and trunk minima that the
  /// SVM accepted, which would otherwise lift the TIN. seed_radius 0 switches it off.
  double seed_radius = 2.0;      ///< m, [0, 50]
  double seed_max_slope = 30.0;  ///< degrees, [0, 89]
  double seed_tolerance = 0.25;  ///< m, [0, 10]
  /// Low-outlier check (a project addition): a seed more than low_outlier_depth below the
  /// median of the column minima within low_outlier_radius is dropped. Radius 0 = off.
  double low_outlier_radius = 0.0;  ///< m, [0, 50]
  double low_outlier_depth = 1.0;   ///< m, > 0
  /// Seed vetting by progressive TIN densification (Axelsson 2000; a terramap addition for
  /// airborne scans): the lowest seed of every densify_cell square starts a TIN, and the other
  /// seeds join it only while they lie within densify_max_dist of it at angles of at most
  /// densify_max_angle. densify_cell 0 = off.
  double densify_cell = 0.0;        ///< m, 0 or [1, 500]
  double densify_max_dist = 1.0;    ///< m, > 0
  double densify_max_angle = 15.0;  ///< degrees, (0, 90)
  /// Start grids, each shifted by half a cell (1: Axelsson's one grid, [1, 4]); a seed is kept
  /// when densify_votes (<= densify_phases) of the densifications take it. The squares are
  /// anchored in world coordinates (the scan's origin added), so tiles agree with their merge.
  int densify_phases = 1;
  int densify_votes = 1;
  /// Seed vetting by the Simple Morphological Filter (Pingel et al. 2013; a terramap addition for
  /// airborne scans): openings of the column-minimum surface with disks of radius 1 cell up to
  /// smrf_window; a column whose surface drops by more than smrf_slope x radius under an opening
  /// is an object and cannot be a seed. Low outliers (low_outlier_radius / low_outlier_depth)
  /// are left out of its surface. smrf_window 0 = off.
  double smrf_window = 0.0;  ///< m, 0 or [column size, 500]; Pingel's single setting 18
  double smrf_slope = 0.15;  ///< rise over run, [0.01, 10]; Pingel 0.15
  /// Vertical-structure columns (a project addition): a column holding points between
  /// structure_low and structure_high above the TIN (a trunk, bush or wall rising from the
  /// ground) labels ground only up to structure_ground_above. Off when it is >= ground_above.
  double structure_low = 0.3;           ///< m, [0, 10]
  double structure_high = 2.0;          ///< m, > structure_low
  double structure_ground_above = 0.05;  ///< m, >= 0
  /// The input cloud's up axis: rotated into z-up first (features, seeds, TIN and heights are in
  /// the rotated frame; sensor_origin is given in the cloud's frame). A property of the clouds,
  /// not of a model: model files do not store it (a model file read gives z).
  UpAxis up = UpAxis::kPlusZ;
  void validate() const;
  /// The morphological filter's settings (its cell is the column size).
  SmrfParams smrfParams() const;

  /// Every setting of the pipeline, described once (terramap/core/settings.hpp): model-file
  /// keys and values (in this order), CLI flags, params.yaml and validate()'s ranges all come
  /// from this table.
  static const Settings<GroundParams>& settings();
};

/// The labelling rule (eq. 13-15 with the terramap slope and structure terms): a point `h` m
/// above the TIN (NaN: none) under a TIN triangle of gradient `grad` is ground when
/// -ground_below <= h <= limit. structure_column: the point's column holds a vertical structure
/// and the rule is on (structure_ground_above < ground_above).
inline bool groundByHeight(float h, float grad, bool structure_column, const GroundParams& P) {
  float lim = float(structure_column ? P.structure_ground_above : P.ground_above);
  if (P.ground_above_slope > 0) lim += float(P.ground_above_slope) * grad;
  return h <= lim && h >= -float(P.ground_below);  // NaN compares false
}

struct GroundResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed
  size_t points = 0, invalid = 0, columns = 0, seeds = 0, seeds_dropped = 0;
  size_t ground = 0, non_ground = 0, unclassified = 0, outside_hull = 0;
  double grid_ms = 0, features_ms = 0, classify_ms = 0, seed_ms = 0, tin_ms = 0, label_ms = 0, total_ms = 0;
  std::vector<uint32_t> labels;  ///< per input point: 1 ground, 0 non-ground, 2 not classified
  std::vector<float> height;     ///< per input point: height above the TIN (m), NaN if none
};

/// A trained ground classifier with the parameters it was trained under.
struct GroundModel {
  static constexpr int kFormatVersion = 1;
  std::string name = "custom";
  std::string trained_on;   ///< free text: which scans
  double cv_accuracy = -1;  ///< k-fold CV accuracy on the training columns, -1 if not run
  GroundParams params;
  SvmModel svm;

  std::string serialize() const;
  /// Throws terramap::Error ("not a terramap ground model", "format version N, this build
  /// reads 1", ...) on anything wrong.
  static GroundModel deserialize(const std::string& text);
};

/// The pipeline as a stateful estimator: construct once, run() scan after scan; buffers are
/// reused, so a sensor loop allocates nothing in steady state. Not thread-safe; one per thread.
class GroundEstimator {
 public:
  /// Throws terramap::Error on invalid params or a model whose feature count does not match.
  explicit GroundEstimator(GroundModel model);
  /// Labels one scan. The result stays valid until the next run(). An empty or all-invalid
  /// scan, or one without any ground seed, gives status kFailed with a message. With
  /// params.up other than z the scan is rotated into z-up first (labels in input order).
  const GroundResult& run(const Scan& scan);
  const GroundModel& model() const { return model_; }
  /// TIN of the last run's seeds, in the z-up frame (upRotation(params.up) x the scan's points).
  const Tin& tin() const { return tin_; }
  Tin releaseTin() { return std::move(tin_); }
  /// Per point of the last run: gradient of the TIN triangle under it (0 outside the hull);
  /// empty unless ground_above_slope > 0.
  const std::vector<float>& gradient() const { return grad_; }

 private:
  GroundModel model_;
  GroundFeatureParams feature_params_;  ///< model_.params.features, sensor_origin in the z-up frame
  Scan upright_;                        ///< the scan rotated into z-up (params.up other than z)
  GroundResult result_;
  ColumnGrid grid_;
  GroundFeatureMatrix features_;
  GroundFeatureWorkspace workspace_;
  std::vector<float> seed_z_;
  std::vector<Point> seeds_;
  Tin tin_;
  std::vector<int32_t> face_cache_;
  std::vector<uint8_t> structure_;
  std::vector<float> grad_;
  std::vector<uint32_t> outside_;
  std::vector<uint8_t> seed_cell_;
  std::vector<float> smrf_z_;
  std::vector<uint8_t> smrf_ground_, low_, keep_;
  std::vector<uint32_t> labels_buf_;
  std::vector<float> height_buf_;
};

/// Runs the whole pipeline on one scan (a one-shot GroundEstimator). Throws terramap::Error on invalid params or a model
/// whose feature count does not match; an empty or all-invalid scan gives status kFailed.
/// When `tin_out` is given, the TIN of the seeds is left there (in the z-up frame: see tin()).
GroundResult runGround(const Scan& scan, const GroundModel& model, Tin* tin_out = nullptr);

/// Training rows from one labelled scan: the features of every column minimum whose truth is
/// 1 (ground, y = +1) or 0 (non-ground, y = -1); truth 2 is skipped. The scan is rotated into
/// z-up first as run() does (params.up).
struct GroundSamples {
  int dims = 0;
  std::vector<float> X;
  std::vector<int8_t> y;
};
void appendGroundSamples(const Scan& scan, const std::vector<uint32_t>& truth,
                         const GroundParams& params, GroundSamples& out);
/// Keeps a uniform random subset of at most max_rows rows (in their order; std::mt19937(seed)),
/// as ground-train --max-samples / --seed do.
void subsampleGroundSamples(GroundSamples& samples, size_t max_rows, uint32_t seed);

/// Zhou et al. Table I: what the column-minimum filter keeps, against the truth.
struct ColumnAnalysis {
  size_t points = 0, columns = 0;
  size_t only_ground = 0, only_non_ground = 0, both_ground_selected = 0, both_non_ground_selected = 0;
  size_t no_truth = 0;  ///< columns whose points are all ignored
  double accuracyBoth() const {
    const size_t b = both_ground_selected + both_non_ground_selected;
    return b ? double(both_ground_selected) / double(b) : 0.0;
  }
};
ColumnAnalysis analyzeColumns(const Scan& scan, const std::vector<uint32_t>& truth,
                              const ColumnGridParams& params);

}  // namespace terramap
