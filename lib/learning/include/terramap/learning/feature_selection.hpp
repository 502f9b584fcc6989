#pragma once
// Feature selection by AdaBoost with a fuzzy-SVM weak learner (Zhou et al. 2012 §6.2,
// Algorithm 1). Discrete AdaBoost in the form of Viola & Jones (2001): sample weights start at
// 1/(2m) for the m positives and 1/(2l) for the l negatives; every round normalises them, trains
// one weak classifier per candidate feature (a fuzzy SVM on that feature alone, memberships =
// the boosting weights scaled to mean 1, so that each weight scales its sample's C), takes the
// feature of least weighted error eps_t, and multiplies the weight of every correctly classified
// sample by beta_t = eps_t / (1 - eps_t). Each round selects a feature not selected before, so
// `select` rounds give `select` distinct features, in the order they were chosen.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "terramap/core/types.hpp"
#include "terramap/learning/fuzzy_svm.hpp"

namespace terramap {

struct FeatureSelectionParams {
  /// Features to select (= boosting rounds); paper 5; >= 1 and <= the candidate count.
  int select = 5;
  /// The weak learner: RBF fuzzy SVM on one standardised feature.
  FuzzySvmParams weak{SvmParams::Kernel::kRbf, 10.0, 1.0, 1e-3, 4000};
  /// Samples used for boosting ([20, weak.max_samples]); above it, a class-stratified random
  /// subset of this size (fixed seed) is boosted on.
  size_t max_samples = 1500;
  unsigned seed = 1;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<FeatureSelectionParams>& settings();
  void validate() const;
};

struct FeatureSelectionResult {
  Status status = Status::kNotRun;
  std::vector<int> selected;          ///< column indices, in the order chosen
  std::vector<double> round_error;    ///< eps_t of the chosen feature, per round
  std::vector<double> alpha;          ///< log(1 / beta_t), the weak classifier's vote
  /// round_errors[t][j]: weighted error of feature j in round t (NaN once j is selected).
  std::vector<std::vector<double>> round_errors;
  size_t samples = 0;                 ///< rows boosted on (after subsampling)
  double ms = 0;
};

/// Runs Algorithm 1 on X (n rows, `dims` floats a row, row-major) and y (+1 / -1). Throws
/// terramap::Error on bad sizes, a single class, non-finite values, select > dims or invalid
/// params.
FeatureSelectionResult selectFeaturesAdaBoost(const std::vector<float>& X,
                                              const std::vector<int8_t>& y, int dims,
                                              const FeatureSelectionParams& params);

/// Indices of a class-stratified random subset of at most `max` rows (fixed `seed`, sorted):
/// each class keeps its share of the rows. All rows when n <= max.
std::vector<size_t> stratifiedSubset(const std::vector<int8_t>& y, size_t max, unsigned seed);

}  // namespace terramap
