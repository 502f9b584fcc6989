#pragma once
// Binary SVM over libsvm (Chang & Lin), with feature standardisation stored in the model.
// libsvm stays inside svm.cpp.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

/// One (C, gamma) cell of a cross-validation grid (the visual, terrain and object classifiers'
/// choice of C and gamma; parsimoniousCell() in ovo_svm.hpp picks one).
struct CvCell {
  double C = 0, gamma = 0, accuracy = 0;
};

struct SvmParams {
  enum class Kernel { kLinear, kRbf };
  Kernel kernel = Kernel::kLinear;  ///< Zhou et al. §5.4: linear for LIDAR ground
  double C = 100.0;                 ///< soft-margin cost; paper 100 (by cross-validation); > 0
  double gamma = 0.0;               ///< RBF width (1/feature units^2); 0 = 1/dims; >= 0
  double eps = 1e-3;                ///< libsvm stopping tolerance; > 0
  double cache_mb = 200.0;          ///< libsvm kernel cache (MB); > 0
  /// Class weights: C of the +1 / -1 class is C x weight (libsvm -w; Yi et al. 2014 §3.5 weigh
  /// terrain classes by their counts); > 0, 1 = unweighted. Training only (not serialised).
  double weight_positive = 1.0;
  double weight_negative = 1.0;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<SvmParams>& settings();
  void validate() const;
};

/// Per-feature z-score scaling, x' = (x - mean) / scale, fitted on the training rows.
struct Standardizer {
  std::vector<double> mean, scale;
  void fit(const std::vector<float>& X, int dims);
  int dims() const { return int(mean.size()); }
};

struct SvmTrainResult {
  size_t samples = 0, positives = 0, negatives = 0, support_vectors = 0;
  double train_accuracy = 0.0;  ///< on the training rows
  double train_ms = 0.0;
};

/// A trained binary classifier. Labels are +1 (positive class) / -1.
class SvmModel {
 public:
  /// Trains on `X` (row-major, `dims` values a row) and `y` (+1 / -1). Standardisation is
  /// fitted here and kept. Throws terramap::Error on bad sizes, a single class, or bad params.
  SvmTrainResult train(const std::vector<float>& X, const std::vector<int8_t>& y, int dims,
                       const SvmParams& params);
  /// Signed decision value of one raw (unscaled) row; > 0 means the positive class.
  double decision(const float* row) const;
  int dims() const { return scaler_.dims(); }
  bool trained() const { return !sv_.empty() || !w_.empty(); }
  const SvmParams& params() const { return params_; }
  /// Linear kernel only: weights on standardised features and bias (decision = w.x' + b).
  const std::vector<double>& linearWeights() const { return w_; }
  double bias() const { return b_; }
  /// The stored standardisation (x' = (x - mean) / scale).
  const Standardizer& standardizer() const { return scaler_; }
  /// RBF kernel only: standardised support vectors and their coefficients alpha_i y_i
  /// (decision = bias + sum_i coef_i exp(-gamma |x' - sv_i|^2)).
  const std::vector<std::vector<float>>& supportVectors() const { return sv_; }
  const std::vector<double>& coefficients() const { return coef_; }

  /// Decision values of n raw rows (row-major, dims() floats a row) computed by libsvm's own
  /// svm_predict_values on the stored model: the reference that faster evaluators are measured
  /// against. Equal to decision() up to rounding.
  void decisionsLibsvm(const float* rows, size_t n, double* out) const;

  /// Text serialisation (one block, versioned by the enclosing model file).
  std::string serialize() const;
  /// Parses serialize() output; throws terramap::Error ("SVM: ...", naming the key) on anything
  /// else: no final newline (a block cut inside its last number), a key missing, unknown or
  /// given twice, a number that is not a strict decimal (terramap/core/parse.hpp: no hex, inf,
  /// nan or overflow), sizes that disagree with svm_dims, svm_C or svm_gamma <= 0, a scale_std
  /// <= 0, a linear model without svm_weights or an rbf one without support vectors.
  static SvmModel deserialize(std::string_view text);

 private:
  static SvmModel deserializeUnchecked(std::string_view text);  ///< deserialize() without cleaning messages
  SvmParams params_;
  Standardizer scaler_;
  std::vector<double> w_;             // linear: collapsed weights
  double b_ = 0.0;                    // decision offset (-rho, sign-fixed)
  std::vector<double> coef_;          // RBF: alpha_i y_i (sign-fixed)
  std::vector<std::vector<float>> sv_;  // RBF: standardised support vectors
};

/// k-fold cross-validated accuracy of `params` on (X, y), folds split by a fixed seed.
double crossValidateSvm(const std::vector<float>& X, const std::vector<int8_t>& y, int dims,
                        const SvmParams& params, int folds);

}  // namespace terramap
