#pragma once
// Zhou et al.'s f1..f8 (2012 §5.3, eq. 6-12) as a PCL feature: a pcl::Feature with its own
// point type, used as a PCL user uses pcl::FPFHEstimation.
//
//   terramap::GroundFeatureEstimation<pcl::PointXYZ> est;
//   est.setInputCloud(cloud);              // optionally setIndices(): where to report features
//   est.setColumnParams(grid);             // column size (m); the search radius and K are unused
//   pcl::PointCloud<terramap::GroundFeatureSignature> features;
//   est.compute(features);                 // features[i] belongs to point (*indices)[i]
//
// The features belong to the column minima of the whole input (its lowest point in every
// column of the grid). features[i] holds f1..f8 when point (*indices)[i] is a column minimum and
// NaN otherwise, and a feature switched off in the params is NaN everywhere; getColumnMinima()
// and getFeatureMatrix() give the minima and their rows packed (the ground SVM's input). The
// cloud is read in place through a strided view (no copy). No search tree is built: the
// neighbourhoods are the grid's eight neighbour columns, so setRadiusSearch / setKSearch are
// not needed. As pcl::Feature, compute() leaves `output` empty (and PCL_ERROR says why) without
// input, on an empty input, or with a search surface other than the input; invalid params throw
// terramap::Error. Instantiated for the types of terramap/core/pcl_point_types.hpp; another type:
// include terramap/features/impl/ground_feature_estimation.hpp and instantiate it.
#include <cstdint>
#include <memory>
#include <ostream>
#include <vector>

#include <pcl/features/feature.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include "terramap/core/pcl_point_types.hpp"
#include "terramap/geometry/column_grid.hpp"
#include "terramap/geometry/ground_features.hpp"

namespace terramap {

/// f1..f8 of one point, in groundFeatureNames() order; NaN where not computed.
struct GroundFeatureSignature {
  float features[kNumGroundFeatures];
  static constexpr int descriptorSize() { return kNumGroundFeatures; }
  friend std::ostream& operator<<(std::ostream& os, const GroundFeatureSignature& p) {
    os << '(';
    for (int k = 0; k < kNumGroundFeatures; ++k) os << (k ? ", " : "") << p.features[k];
    return os << ')';
  }
};

template <typename PointInT>
class GroundFeatureEstimation : public pcl::Feature<PointInT, GroundFeatureSignature> {
 public:
  using Ptr = std::shared_ptr<GroundFeatureEstimation<PointInT>>;
  using ConstPtr = std::shared_ptr<const GroundFeatureEstimation<PointInT>>;
  using PointCloudOut = typename pcl::Feature<PointInT, GroundFeatureSignature>::PointCloudOut;

  GroundFeatureEstimation() { this->feature_name_ = "GroundFeatureEstimation"; }

  /// The column grid (cell size in m; validated by compute()).
  void setColumnParams(const ColumnGridParams& p) { grid_params_ = p; }
  const ColumnGridParams& getColumnParams() const { return grid_params_; }
  /// Voxel size, pyramid levels, ray model and sensor origin, enabled features.
  void setFeatureParams(const GroundFeatureParams& p) { params_ = p; }
  const GroundFeatureParams& getFeatureParams() const { return params_; }

  /// The column minima of the last compute(), as indices into the input cloud, column order.
  const pcl::Indices& getColumnMinima() const { return minima_; }
  /// Their feature rows, enabled features only, packed (what the ground SVM reads).
  const GroundFeatureMatrix& getFeatureMatrix() const { return matrix_; }
  const ColumnGrid& getGrid() const { return grid_; }

 protected:
  /// pcl::Feature's checks without its search set-up (the grid is the neighbourhood).
  bool initCompute() override;
  void computeFeature(PointCloudOut& output) override;

 private:
  ColumnGridParams grid_params_;
  GroundFeatureParams params_;
  ColumnGrid grid_;
  GroundFeatureWorkspace workspace_;
  GroundFeatureMatrix matrix_;
  pcl::Indices minima_;
};

#define TERRAMAP_EXTERN_GROUND_FEATURES(T) extern template class GroundFeatureEstimation<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_EXTERN_GROUND_FEATURES)
#undef TERRAMAP_EXTERN_GROUND_FEATURES

}  // namespace terramap

POINT_CLOUD_REGISTER_POINT_STRUCT(terramap::GroundFeatureSignature,
                                  (float[terramap::kNumGroundFeatures], features, ground_features))
