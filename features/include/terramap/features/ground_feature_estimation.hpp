#pragma once
// PCL-style estimator of Zhou et al.'s f1..f8 for the column minima of a cloud:
// setInputCloud(), setParams(), compute(). Light header: no PCL templates are instantiated here.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "terramap/geometry/column_grid.hpp"
#include "terramap/geometry/ground_features.hpp"

namespace terramap {

class GroundFeatureEstimation {
 public:
  using Cloud = pcl::PointCloud<pcl::PointXYZI>;
  void setInputCloud(const Cloud::ConstPtr& cloud) { input_ = cloud; }
  void setColumnParams(const ColumnGridParams& p) { grid_params_ = p; }
  void setFeatureParams(const GroundFeatureParams& p) { params_ = p; }
  /// Computes one feature row per column minimum; `minima` receives their cloud indices.
  /// Throws terramap::Error when no input was set or params are invalid.
  void compute(GroundFeatureMatrix& out, std::vector<int32_t>& minima);
  const ColumnGrid& getGrid() const { return grid_; }

 private:
  Cloud::ConstPtr input_;
  ColumnGridParams grid_params_;
  GroundFeatureParams params_;
  ColumnGrid grid_;
  Scan scan_;
};

}  // namespace terramap
