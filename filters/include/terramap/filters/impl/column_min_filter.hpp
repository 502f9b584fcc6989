#pragma once
// The implementation of ColumnMinFilter<PointT>, for point types the library does not
// instantiate (column_min_filter.hpp lists those it does).
#include <pcl/filters/impl/filter_indices.hpp>
#include <pcl/type_traits.h>

#include <type_traits>
#include <vector>

#include "terramap/filters/column_min_filter.hpp"

namespace terramap {

template <typename PointT>
void ColumnMinFilter<PointT>::applyFilter(pcl::Indices& indices) {
  static_assert(pcl::traits::has_xyz_v<PointT>, "ColumnMinFilter needs a point type with x, y, z");
  static_assert(sizeof(pcl::index_t) == sizeof(int32_t), "pcl::index_t of 32 bits (PCL_INDEX_SIZE 32)");
  const PointCloud& cloud = *this->input_;
  const pcl::Indices& sel = *this->indices_;
  subset_ = this->indices_;
  // The points in place: x, y, z are consecutive floats in every PCL_ADD_POINT4D type.
  const PointView view(cloud.empty() ? nullptr : &cloud[0].x, sizeof(PointT), sel.size(),
                       reinterpret_cast<const int32_t*>(sel.data()));
  grid_.build(view, params_);  // throws terramap::Error on bad params
  std::vector<char> is_min(sel.size(), 0);
  for (int32_t m : grid_.minima()) is_min[size_t(m)] = 1;
  indices.clear();
  if (this->extract_removed_indices_) this->removed_indices_->clear();
  for (size_t k = 0; k < sel.size(); ++k) {
    const bool keep = bool(is_min[k]) != this->negative_;
    if (keep) indices.push_back(sel[k]);
    else if (this->extract_removed_indices_) this->removed_indices_->push_back(sel[k]);
  }
}

}  // namespace terramap
