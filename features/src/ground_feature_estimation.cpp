#include "terramap/features/ground_feature_estimation.hpp"

#include "terramap/core/error.hpp"

namespace terramap {

void GroundFeatureEstimation::compute(GroundFeatureMatrix& out, std::vector<int32_t>& minima) {
  require(input_ != nullptr, "GroundFeatureEstimation: no input cloud (call setInputCloud)");
  scan_.points.resize(input_->size());
  for (size_t k = 0; k < input_->size(); ++k) {
    const auto& p = (*input_)[k];
    scan_.points[k] = Point{p.x, p.y, p.z, p.intensity};
  }
  grid_.build(scan_, grid_params_);
  computeGroundFeatures(scan_, grid_, params_, out);
  minima = grid_.minima();
}

}  // namespace terramap
