#pragma once
// The bounded training database of online learning (Zhou et al. 2012 §7.2): rows of the selected
// visual features with their labels. When new rows come in and the database is full, the old rows
// with the largest D(x) = f(x) / y (eq. 21-22: far on the right side of the decision boundary,
// contributing least to it) are dropped, and of the new candidates those with the most negative
// D(x) (the most misclassified) are added first.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {

struct TrainingDatabaseParams {
  /// Rows kept at most, [50, 1000000]. Default: the first frame's max_train_samples.
  size_t capacity = 3000;
  /// New rows added by one update at most, [1, capacity]: the rest of the candidates wait
  /// for the next trigger.
  size_t max_new = 600;
  /// reset() keeps an equal number of each class (as VisualTrainParams::balance_classes trains
  /// the first classifier) instead of each class's share.
  bool balance_classes = false;
  void validate() const;
};

/// TrainingDatabaseParams' settings (online_parts_settings.hpp) bound to their fields; validate() reads them.
const Settings<TrainingDatabaseParams>& trainingDatabaseSettings();

struct TrainingDatabaseUpdate {
  size_t candidates = 0;  ///< rows offered
  size_t added = 0, removed = 0;
  size_t size = 0;        ///< rows after the update
  size_t ground = 0, non_ground = 0;  ///< of them
};

class TrainingDatabase {
 public:
  TrainingDatabase(int dims, const TrainingDatabaseParams& params);
  /// Replaces the content by (X, y) (row-major, dims() floats a row; y +1 / -1), keeping a
  /// class-stratified (or, with balance_classes, class-balanced) subset of at most capacity rows
  /// (fixed seed).
  void reset(const std::vector<float>& X, const std::vector<int8_t>& y);
  /// Adds up to max_new of the candidate rows, most negative D(x) = model.decision(x) * y first
  /// (rows with D >= 0, which the model already classifies right, are added after all others
  /// and only when `keep_correct`), dropping the old rows with the largest D(x) under `model`
  /// when the database would exceed its capacity. max_new > 0 overrides params.max_new for this
  /// update (e.g. a LIDAR refresh adds more rows at once).
  TrainingDatabaseUpdate update(const std::vector<float>& X, const std::vector<int8_t>& y, const SvmModel& model,
                                bool keep_correct = false, size_t max_new = 0);
  int dims() const { return dims_; }
  size_t size() const { return y_.size(); }
  size_t count(int8_t label) const;
  const std::vector<float>& rows() const { return X_; }
  const std::vector<int8_t>& labels() const { return y_; }

 private:
  int dims_;
  TrainingDatabaseParams params_;
  std::vector<float> X_;
  std::vector<int8_t> y_;
};

}  // namespace terramap
