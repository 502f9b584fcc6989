#pragma once
// pcl::FilterIndices plugin over terramap::ColumnGrid: keeps the lowest point of every square
// column (Zhou et al. 2012 §5.2; pcl::GridMinimum is the same shape). Instantiated for
// pcl::PointXYZI only (see column_min_filter.cpp).
#include <pcl/filters/filter_indices.h>
#include <pcl/point_types.h>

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
  const pcl::Indices& getSubsetIndices() const { return subset_; }

 protected:
  void applyFilter(pcl::Indices& indices) override;

 private:
  ColumnGridParams params_;
  ColumnGrid grid_;
  pcl::Indices subset_;
};

extern template class ColumnMinFilter<pcl::PointXYZI>;

}  // namespace terramap
