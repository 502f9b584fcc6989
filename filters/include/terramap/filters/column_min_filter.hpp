#pragma once
// pcl::FilterIndices plugin over terramap::ColumnGrid: keeps the lowest point of every square
// column (Zhou et al. 2012 §5.2; pcl::GridMinimum is the same shape). Any point type with x, y,
// z (PCL_ADD_POINT4D) works, and the cloud is not copied: the grid reads the points in place
// through a PointView over the cloud and its indices. Instantiated in the library for PointXYZ,
// PointXYZI, PointXYZL, PointXYZRGB, PointXYZRGBA, PointXYZRGBL, PointXYZINormal and
// PointNormal; for another type include terramap/filters/impl/column_min_filter.hpp and
// instantiate it (template class terramap::ColumnMinFilter<MyPoint>;).
#include <pcl/filters/filter_indices.h>
#include <pcl/point_types.h>

#include "terramap/core/pcl_point_types.hpp"
#include "terramap/geometry/column_grid.hpp"

namespace terramap {

template <typename PointT>
class ColumnMinFilter : public pcl::FilterIndices<PointT> {
 public:
  using Base = pcl::FilterIndices<PointT>;
  using PointCloud = typename Base::PointCloud;

  ColumnMinFilter() : Base(false) { this->filter_name_ = "ColumnMinFilter"; }
  explicit ColumnMinFilter(bool extract_removed_indices) : Base(extract_removed_indices) {
    this->filter_name_ = "ColumnMinFilter";
  }
  /// Column edge (m); paper 0.5. Validated when filtering.
  void setColumnSize(double s) { params_.cell_size = s; }
  double getColumnSize() const { return params_.cell_size; }
  void setParams(const ColumnGridParams& p) { params_ = p; }
  /// The column grid of the last filter() call, over the points selected by setIndices()
  /// (grid point indices refer to that subset, in order; see getSubsetIndices()).
  const ColumnGrid& getGrid() const { return grid_; }
  const pcl::Indices& getSubsetIndices() const {
    static const pcl::Indices kNone;
    return subset_ ? *subset_ : kNone;
  }

 protected:
  void applyFilter(pcl::Indices& indices) override;

 private:
  ColumnGridParams params_;
  ColumnGrid grid_;
  pcl::IndicesConstPtr subset_;  // the indices of the last filter() call (shared, not copied)
};

#define TERRAMAP_EXTERN_COLUMN_MIN_FILTER(T) extern template class ColumnMinFilter<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_EXTERN_COLUMN_MIN_FILTER)
#undef TERRAMAP_EXTERN_COLUMN_MIN_FILTER

}  // namespace terramap
