#pragma once
// terramap's ground segmentation (Zhou et al. 2012 §5-6.1: column minima, f1..f8, SVM seeds,
// Delaunay TIN, every point by its height above the TIN) as a PCL plugin, shaped like
// pcl::ProgressiveMorphologicalFilter: setInputCloud(), optionally setIndices(), then
// extract(ground) gives the indices of the ground points.
//
//   terramap::GroundSegmentation<pcl::PointXYZ> seg;
//   seg.setModel(terramap::GroundModel::deserialize(io::readTextFile("vehicle.model")));
//   seg.setInputCloud(cloud);
//   pcl::Indices ground;
//   seg.extract(ground);
//
// The estimator keeps its buffers between calls, so a 10 Hz loop pays its set-up once. The
// selected points are gathered into the pipeline's own point array (16 bytes a point: the
// pipeline reads every point several times, in its layout); the column-minimum filter
// (column_min_filter.hpp) reads the cloud in place. Instantiated for PointXYZ, PointXYZI,
// PointXYZL, PointXYZRGB, PointXYZRGBA, PointXYZRGBL, PointXYZINormal and PointNormal;
// another type: include terramap/filters/impl/ground_segmentation.hpp and instantiate it.
#include <memory>

#include <pcl/pcl_base.h>
#include <pcl/point_types.h>

#include "terramap/core/pcl_point_types.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap {

template <typename PointT>
class GroundSegmentation : public pcl::PCLBase<PointT> {
 public:
  using Ptr = std::shared_ptr<GroundSegmentation<PointT>>;
  using ConstPtr = std::shared_ptr<const GroundSegmentation<PointT>>;

  GroundSegmentation() = default;
  /// The model: its features, SVM and every pipeline setting (GroundParams::settings()).
  /// Throws terramap::Error on a model whose settings are invalid.
  void setModel(const GroundModel& model) { estimator_ = std::make_unique<GroundEstimator>(model); }
  /// The model with some settings changed (e.g. ground_above); validated.
  void setModel(const GroundModel& model, const GroundParams& params) {
    GroundModel m = model;
    m.params = params;
    setModel(m);
  }
  const GroundModel& getModel() const;
  /// The indices (into the input cloud) of the ground points among the selected ones. Throws
  /// terramap::Error without a model or input, and when the pipeline fails (no ground seed:
  /// the message says why); pcl's initCompute() rules apply to the indices.
  void extract(pcl::Indices& ground);
  /// The last extract()'s result: a label for every selected point, in the order of the
  /// indices (1 ground, 0 non-ground, 2 not classified), counts and timings.
  const GroundResult& getResult() const;

 private:
  std::unique_ptr<GroundEstimator> estimator_;
  Scan scan_;
  const GroundResult* result_ = nullptr;
};

#define TERRAMAP_EXTERN_GROUND_SEGMENTATION(T) extern template class GroundSegmentation<T>;
TERRAMAP_PCL_POINT_TYPES(TERRAMAP_EXTERN_GROUND_SEGMENTATION)
#undef TERRAMAP_EXTERN_GROUND_SEGMENTATION

}  // namespace terramap
