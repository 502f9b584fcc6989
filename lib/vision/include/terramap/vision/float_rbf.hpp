#pragma once
// The RBF decision function of a trained SvmModel in float, laid out for the compiler's
// vectoriser: support vectors dimension-major, padded to whole blocks (zero coefficients), and a
// branch-free exponential. The dense visual classifier (dense_classifier.hpp) and the terrain
// classifier (terrain_classifier.hpp) evaluate their SVMs with it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/learning/fast_exp.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {

class FloatRbfSvm {
 public:
  static constexpr size_t kBlock = 32;  ///< support vectors per vectorised block

  FloatRbfSvm() = default;
  /// Throws terramap::Error unless `svm` is a trained RBF model.
  explicit FloatRbfSvm(const SvmModel& svm) {
    require(svm.trained() && svm.params().kernel == SvmParams::Kernel::kRbf, "float rbf: needs a trained RBF SVM");
    dims_ = size_t(svm.dims());
    const Standardizer& sc = svm.standardizer();
    a_.resize(dims_);
    b_.resize(dims_);
    for (size_t d = 0; d < dims_; ++d) {
      a_[d] = float(1.0 / sc.scale[d]);
      b_[d] = float(-sc.mean[d] / sc.scale[d]);
    }
    const auto& sv = svm.supportVectors();
    nsv_pad_ = (sv.size() + kBlock - 1) / kBlock * kBlock;
    svT_.assign(dims_ * nsv_pad_, 0.f);
    coef_.assign(nsv_pad_, 0.f);
    for (size_t i = 0; i < sv.size(); ++i) {
      coef_[i] = float(svm.coefficients()[i]);
      for (size_t d = 0; d < dims_; ++d) svT_[d * nsv_pad_ + i] = sv[i][d];
    }
    gamma_ = float(svm.params().gamma);
    bias_ = float(svm.bias());
  }

  size_t dims() const { return dims_; }
  /// The standardisation z_d = raw_d * a_d + b_d of the model's Standardizer.
  const std::vector<float>& a() const { return a_; }
  const std::vector<float>& b() const { return b_; }

  /// The decision value of a standardised feature row z (dims() values).
  float decisionStandardized(const float* z) const {
    float acc[kBlock] = {};
    for (size_t i0 = 0; i0 < nsv_pad_; i0 += kBlock) {
      float d2[kBlock] = {};
      for (size_t d = 0; d < dims_; ++d) {
        const float* s = &svT_[d * nsv_pad_ + i0];
        const float zd = z[d];
        for (size_t k = 0; k < kBlock; ++k) {
          const float e = zd - s[k];
          d2[k] += e * e;
        }
      }
      const float* c = &coef_[i0];
      for (size_t k = 0; k < kBlock; ++k) acc[k] += c[k] * fastExp(-gamma_ * d2[k]);
    }
    float sum = bias_;
    for (size_t k = 0; k < kBlock; ++k) sum += acc[k];
    return sum;
  }

 private:
  size_t dims_ = 0, nsv_pad_ = 0;
  std::vector<float> a_, b_, svT_, coef_;
  float gamma_ = 0, bias_ = 0;
};

}  // namespace terramap
