#pragma once
// The implementation of GroundSegmentation<PointT>, for point types the library does not
// instantiate (ground_segmentation.hpp lists those it does).
#include <pcl/impl/pcl_base.hpp>
#include <pcl/type_traits.h>

#include "terramap/core/error.hpp"
#include "terramap/filters/ground_segmentation.hpp"

namespace terramap {

template <typename PointT>
const GroundModel& GroundSegmentation<PointT>::getModel() const {
  require(estimator_ != nullptr, "GroundSegmentation: no model (setModel)");
  return estimator_->model();
}

template <typename PointT>
void GroundSegmentation<PointT>::extract(pcl::Indices& ground) {
  static_assert(pcl::traits::has_xyz_v<PointT>, "GroundSegmentation needs a point type with x, y, z");
  ground.clear();
  require(estimator_ != nullptr, "GroundSegmentation: no model (setModel)");
  if (!this->initCompute()) throw Error("GroundSegmentation: no input cloud, or indices outside it");
  const pcl::PointCloud<PointT>& cloud = *this->input_;
  const pcl::Indices& sel = *this->indices_;
  scan_.points.resize(sel.size());
  scan_.origin.setZero();
  scan_.has_intensity = false;
  for (size_t k = 0; k < sel.size(); ++k) {
    const PointT& p = cloud[size_t(sel[k])];
    Point& q = scan_.points[k];
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    if constexpr (pcl::traits::has_intensity_v<PointT>) q.intensity = p.intensity;
    else q.intensity = 0.f;
  }
  if constexpr (pcl::traits::has_intensity_v<PointT>) scan_.has_intensity = true;
  const GroundResult& r = estimator_->run(scan_);
  result_ = &r;
  this->deinitCompute();
  if (r.status != Status::kOk) throw Error("GroundSegmentation: " + r.message);
  for (size_t k = 0; k < sel.size(); ++k)
    if (r.labels[k] == 1) ground.push_back(sel[k]);
}

template <typename PointT>
const GroundResult& GroundSegmentation<PointT>::getResult() const {
  require(result_ != nullptr, "GroundSegmentation: no result before extract()");
  return *result_;
}

}  // namespace terramap
