#pragma once
// Fuzzy SVM (Lin & Wang 2002): a C-SVM in which every training sample i carries a membership
// s_i > 0 that scales its box constraint, 0 <= alpha_i <= s_i C. A sample with a large membership
// pulls the decision surface harder. Zhou et al. 2012 §6.2 (Algorithm 1) use it as AdaBoost's
// weak learner, with the boosting weights as memberships.
//
// libsvm has no per-sample weights, so this is our own SMO solver: the working-set selection
// with second-order information of Fan, Chen & Lin (JMLR 2005), the same as libsvm's, without
// shrinking, on a precomputed kernel matrix (float, n x n: samples are capped by
// FuzzySvmParams::max_samples). With every membership 1 it solves the problem libsvm solves;
// a test checks the two agree.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/types.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {

struct FuzzySvmParams {
  SvmParams::Kernel kernel = SvmParams::Kernel::kRbf;
  /// Soft-margin cost before scaling by the membership; > 0.
  double C = 10.0;
  /// RBF width on standardised features (1 / std^2); 0 = 1 / dims; >= 0.
  double gamma = 1.0;
  /// KKT stopping tolerance (libsvm's eps); > 0.
  double eps = 1e-3;
  /// Samples allowed (the kernel matrix is max_samples^2 floats); [2, 20000].
  size_t max_samples = 4000;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<FuzzySvmParams>& settings();
  void validate() const;
};

struct FuzzySvmResult {
  Status status = Status::kNotRun;
  size_t samples = 0, support_vectors = 0, bounded_support_vectors = 0;
  long iterations = 0;
  bool converged = false;  ///< false when the iteration cap (max(10^7, 100 n)) stopped it
  double ms = 0;
};

class FuzzySvm {
 public:
  /// Trains on n rows of X (row-major, `dims` floats a row), labels y (+1 / -1) and memberships
  /// s (n values, each > 0 and finite; nullptr = all 1). Features are standardised (z-score fitted
  /// here, kept). Throws terramap::Error on bad sizes, a single class, non-finite values, n above
  /// max_samples or invalid params.
  FuzzySvmResult train(const float* X, size_t n, int dims, const int8_t* y, const double* s,
                       const FuzzySvmParams& params);
  /// Signed decision value of one raw row; > 0 means +1.
  double decision(const float* row) const;
  int dims() const { return scaler_.dims(); }
  bool trained() const { return !sv_.empty(); }
  double rho() const { return rho_; }

 private:
  FuzzySvmParams params_;
  double gamma_ = 0;
  Standardizer scaler_;
  std::vector<float> sv_;      // standardised support vectors, row-major
  std::vector<double> coef_;   // alpha_i y_i
  double rho_ = 0;
};

}  // namespace terramap
