#pragma once
// Training a ground model (Zhou et al. 2012 sec. 5.4): the column minima of every labelled scan,
// their features f1..f8 (eqs. 1-8) and their truth train a linear SVM, checked by k-fold
// cross-validation; then, optionally, ground_above chosen among candidates by the whole pipeline's
// F1 on the training scans. No file I/O: `terramap ground-train` reads the scans and truths.
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/learning/svm.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap {

struct GroundTrainParams {
  /// The SVM: linear, C = 100 (sec. 5.4). Only C is a setting of the training; > 0.
  SvmParams svm;
  /// k-fold cross-validation on the training columns; 0 = skipped, else [2, 100].
  int folds = 5;
  /// Column minima trained on, at most (a uniform random subset); [10, 10^8].
  size_t max_samples = 20000;
  /// Seed of that subset.
  unsigned seed = 1;
  /// Each setting described once (key, unit, range, help): the flags of `terramap ground-train`.
  static const Settings<GroundTrainParams>& settings();
  void validate() const;
};

/// One labelled scan: its truth per point, 1 ground, 0 non-ground, 2 left out.
struct LabelledScan {
  const Scan* scan = nullptr;
  const std::vector<uint32_t>* truth = nullptr;
};

struct GroundTrainResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed
  int failed_scan = -1; ///< the scan the failure belongs to (-1: none in particular)
  GroundModel model;    ///< `params` with the trained SVM and its cross-validation accuracy
  std::vector<size_t> scan_samples;  ///< labelled column minima of each scan, before the subset
  size_t samples = 0;                ///< rows trained on (after the subset)
  SvmTrainResult svm;
  double samples_ms = 0, cv_ms = 0, total_ms = 0;
};

/// Trains a ground model with `params` (the pipeline's settings, stored in the model) on `scans`.
/// Throws terramap::Error on invalid params. Truth whose size differs from its scan's, or no
/// labelled column minimum at all, gives status kFailed with a one-line message (failed_scan
/// says which scan, when one).
GroundTrainResult trainGroundModel(const std::vector<LabelledScan>& scans, const GroundParams& params,
                                   const GroundTrainParams& train, const std::string& name = "custom");

struct GroundAboveTuning {
  Status status = Status::kNotRun;
  std::string message;
  int failed_scan = -1;
  double best = 0;                    ///< the candidate chosen (the first of equal F1s)
  std::vector<double> candidates;     ///< as given
  std::vector<double> mean_f1;        ///< the pipeline's mean F1 over the scans, per candidate
};

/// Throws terramap::Error unless `candidates` is not empty and `params` with each as its
/// ground_above is valid (what tuneGroundAbove checks first; a caller may check before reading scans).
void checkGroundAboveCandidates(const GroundParams& params, const std::vector<double>& candidates);

/// ground_above chosen among `candidates` (m; each within GroundParams' range) by the mean F1 of
/// the whole pipeline with `model` over `scans` (the model's ground_above is not changed here).
/// Throws terramap::Error on an empty or invalid candidate list.
GroundAboveTuning tuneGroundAbove(const GroundModel& model, const std::vector<LabelledScan>& scans,
                                  const std::vector<double>& candidates);

}  // namespace terramap
