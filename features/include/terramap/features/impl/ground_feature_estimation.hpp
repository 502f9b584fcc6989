#pragma once
// The implementation of GroundFeatureEstimation<PointInT>, for point types the library does not
// instantiate (ground_feature_estimation.hpp lists those it does).
#include <algorithm>
#include <iterator>
#include <limits>
#include <utility>

#include <pcl/type_traits.h>

#include "terramap/core/types.hpp"
#include "terramap/features/ground_feature_estimation.hpp"

namespace terramap {

template <typename PointInT>
bool GroundFeatureEstimation<PointInT>::initCompute() {
  // Invalid params throw before any state changes (compute() has no cleanup on a throw).
  grid_params_.validate();
  params_.validate();
  if (!pcl::PCLBase<PointInT>::initCompute()) {
    PCL_ERROR("[terramap::%s::initCompute] Init failed.\n", this->getClassName().c_str());
    return false;
  }
  if (this->input_->empty()) {
    PCL_ERROR("[terramap::%s::compute] input_ is empty!\n", this->getClassName().c_str());
    this->deinitCompute();
    return false;
  }
  if (this->surface_ && !this->fake_surface_ && this->surface_ != this->input_) {
    PCL_ERROR("[terramap::%s::compute] a search surface other than the input is not supported (the features "
              "are those of the input's column minima)\n",
              this->getClassName().c_str());
    this->deinitCompute();
    return false;
  }
  if (!this->surface_ || this->fake_surface_) {
    this->fake_surface_ = true;
    this->surface_ = this->input_;
  }
  return true;
}

template <typename PointInT>
void GroundFeatureEstimation<PointInT>::computeFeature(PointCloudOut& output) {
  static_assert(pcl::traits::has_xyz_v<PointInT>, "GroundFeatureEstimation needs a point type with x, y, z");
  const pcl::PointCloud<PointInT>& cloud = *this->input_;
  // The column minima of the whole input, read in place.
  const PointView view(&cloud[0].x, sizeof(PointInT), cloud.size());
  grid_.build(view, grid_params_);
  computeGroundFeatures(view, grid_, params_, matrix_, &workspace_);
  minima_.assign(grid_.minima().begin(), grid_.minima().end());
  int slot[kNumGroundFeatures];
  for (int f = 0, d = 0; f < kNumGroundFeatures; ++f) slot[f] = params_.enabled[size_t(f)] ? d++ : -1;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto writeRow = [&](GroundFeatureSignature& out, size_t r) {
    for (int f = 0; f < kNumGroundFeatures; ++f) out.features[f] = slot[f] >= 0 ? matrix_.row(r)[slot[f]] : nan;
  };
  const pcl::Indices& want = *this->indices_;
  bool dense = matrix_.dims == kNumGroundFeatures;
  if (this->fake_indices_) {
    // Every point asked for (output[i] is point i): NaN everywhere, then each minimum's row.
    for (GroundFeatureSignature& out : output) std::fill(std::begin(out.features), std::end(out.features), nan);
    for (size_t r = 0; r < minima_.size(); ++r) writeRow(output[size_t(minima_[r])], r);
    dense &= minima_.size() == want.size();
  } else {
    // Some points (e.g. the minima themselves): each looked up among the minima.
    std::vector<std::pair<pcl::index_t, size_t>> row_of(minima_.size());
    for (size_t r = 0; r < minima_.size(); ++r) row_of[r] = {minima_[r], r};
    std::sort(row_of.begin(), row_of.end());
    for (size_t i = 0; i < want.size(); ++i) {
      const auto it = std::lower_bound(row_of.begin(), row_of.end(), std::make_pair(want[i], size_t(0)));
      if (it != row_of.end() && it->first == want[i]) {
        writeRow(output[i], it->second);
      } else {
        std::fill(std::begin(output[i].features), std::end(output[i].features), nan);
        dense = false;
      }
    }
  }
  output.is_dense = dense;
}

}  // namespace terramap
