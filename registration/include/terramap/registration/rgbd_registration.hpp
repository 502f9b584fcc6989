#pragma once
// RgbdIcp (Yi, Song & Cho 2014 Algorithm 3) as a pcl::Registration: pass it wherever PCL takes a
// pcl::Registration<PointXYZRGB, PointXYZRGB>::Ptr (pcl::registration::ELCH, your own pairwise
// loop written for pcl::IterativeClosestPoint), with PCL's names and semantics:
//
//   terramap::RgbdRegistration reg(K);                 // the clouds' pinhole intrinsics
//   pcl::Registration<pcl::PointXYZRGB, pcl::PointXYZRGB>& r = reg;
//   r.setInputSource(src); r.setInputTarget(tgt);      // organised clouds of K's image size
//   r.setMaximumIterations(30); r.setMaxCorrespondenceDistance(0.1);
//   r.align(aligned, guess);                           // guess: T_target_source
//   if (r.hasConverged()) T = r.getFinalTransformation();
//
// This header includes pcl/registration (heavy): include it only where a pcl::Registration is
// wanted; terramap/registration/rgbd_icp.hpp is the light facade with the same calls.
// Forwarded settings: setMaximumIterations (n Gauss-Newton iterations at every pyramid level, as
// RgbdIcp::setMaximumIterations; untouched, the params' per-level list), setMaxCorrespondenceDistance, setRANSACOutlierRejectionThreshold,
// setRANSACIterations. getFitnessScore() is PCL's: the mean squared distance from the moved source
// to its nearest target point (a kd-tree of the target, built on the first such query, not by
// every align()); getResult() has every figure of the RGB-D alignment. Indices (setIndices) are
// not supported: the alignment uses the whole organised source, and align() sets no convergence
// and logs a PCL_ERROR when a subset is given or a cloud is not organised to the image size.
#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pcl/common/point_tests.h>
#include <pcl/point_types.h>
#include <pcl/registration/registration.h>
#include <pcl/search/kdtree.h>

#include "terramap/core/error.hpp"
#include "terramap/registration/rgbd_icp.hpp"

namespace terramap {

namespace detail {

/// pcl::search::KdTree that builds its tree on the first query instead of in setInputCloud()
/// (pcl::Registration::align() hands it the target every time, and only getFitnessScore() asks),
/// and answers queries at holes.
template <typename PointT>
class LazyKdTree : public pcl::search::KdTree<PointT> {
 public:
  using Base = pcl::search::KdTree<PointT>;
  using typename Base::IndicesConstPtr;
  using typename Base::PointCloudConstPtr;
  using pcl::search::Search<PointT>::nearestKSearch;
  using pcl::search::Search<PointT>::radiusSearch;

  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override {
    pending_cloud_ = cloud;
    pending_indices_ = indices;
    pending_ = true;
  }
  /// A query with a NaN or infinite coordinate (a hole of an organised cloud) finds nothing: k
  /// entries of index -1 at distance +inf, where KdTreeFLANN asserts. pcl::Registration's
  /// getFitnessScore() queries every point of the moved source, holes included, and reads entry 0.
  int nearestKSearch(const PointT& p, int k, pcl::Indices& idx, std::vector<float>& d) const override {
    if (!pcl::isFinite(p)) {
      idx.assign(size_t(std::max(k, 1)), -1);
      d.assign(size_t(std::max(k, 1)), std::numeric_limits<float>::infinity());
      return 0;
    }
    build();
    return Base::nearestKSearch(p, k, idx, d);
  }
  int nearestKSearch(pcl::index_t i, int k, pcl::Indices& idx, std::vector<float>& d) const override {
    build();
    return Base::nearestKSearch(i, k, idx, d);
  }
  int radiusSearch(const PointT& p, double r, pcl::Indices& idx, std::vector<float>& d,
                   unsigned int max_nn = 0) const override {
    if (!pcl::isFinite(p)) {
      idx.clear();
      d.clear();
      return 0;
    }
    build();
    return Base::radiusSearch(p, r, idx, d, max_nn);
  }
  int radiusSearch(pcl::index_t i, double r, pcl::Indices& idx, std::vector<float>& d,
                   unsigned int max_nn = 0) const override {
    build();
    return Base::radiusSearch(i, r, idx, d, max_nn);
  }
  /// True once a query built the tree of the last cloud given.
  bool built() const { return !pending_ && this->getInputCloud() != nullptr; }

 private:
  void build() const {
    if (!pending_) return;
    const_cast<LazyKdTree*>(this)->Base::setInputCloud(pending_cloud_, pending_indices_);
    pending_ = false;
  }
  PointCloudConstPtr pending_cloud_;
  IndicesConstPtr pending_indices_;
  mutable bool pending_ = false;
};

}  // namespace detail

class RgbdRegistration : public pcl::Registration<pcl::PointXYZRGB, pcl::PointXYZRGB, float> {
 public:
  using Base = pcl::Registration<pcl::PointXYZRGB, pcl::PointXYZRGB, float>;
  using Ptr = std::shared_ptr<RgbdRegistration>;
  using ConstPtr = std::shared_ptr<const RgbdRegistration>;
  using typename Base::Matrix4;
  using typename Base::PointCloudSource;

  explicit RgbdRegistration(const PinholeIntrinsics& intrinsics = {},
                            const RgbdOdometryParams& params = RgbdOdometryParams()) {
    reg_name_ = "RgbdRegistration";
    tree_.reset(new detail::LazyKdTree<pcl::PointXYZRGB>());
    icp_.setIntrinsics(intrinsics);
    setParams(params);
  }
  void setIntrinsics(const PinholeIntrinsics& k) { icp_.setIntrinsics(k); }
  const PinholeIntrinsics& getIntrinsics() const { return icp_.getIntrinsics(); }
  /// Every odometry setting (RgbdOdometryParams::settings()); PCL's own setters override theirs.
  void setParams(const RgbdOdometryParams& p) {
    icp_.setParams(p);
    max_iterations_ = p.icp_iterations.empty() ? 0 : p.icp_iterations.front();
    corr_dist_threshold_ = p.max_correspondence_m;
    inlier_threshold_ = p.ransac_inlier_m;
    ransac_iterations_ = p.ransac_iterations;
  }
  /// The odometry settings align() uses: setParams()' with PCL's setters applied.
  RgbdOdometryParams getParams() const {
    RgbdOdometryParams p = icp_.getParams();
    if (p.icp_iterations.empty() || p.icp_iterations.front() != max_iterations_)
      p.icp_iterations.assign(1, max_iterations_);
    p.max_correspondence_m = corr_dist_threshold_;
    p.ransac_inlier_m = inlier_threshold_;
    p.ransac_iterations = ransac_iterations_;
    return p;
  }
  /// Every figure of the last alignment (inliers, iterations, timings, status and message).
  const RgbdPairResult& getResult() const { return icp_.getResult(); }

 protected:
  void computeTransformation(PointCloudSource& output, const Matrix4& guess) override {
    converged_ = false;
    if (indices_->size() != input_->size()) {
      PCL_ERROR("[terramap::%s::computeTransformation] indices are not supported (the RGB-D alignment uses "
                "the whole organised source)\n",
                reg_name_.c_str());
      return;
    }
    RgbdOdometryParams p = getParams();
    icp_.setParams(p);
    icp_.setInputSource(input_);
    icp_.setInputTarget(target_);
    try {
      icp_.estimate(guess);
    } catch (const Error& e) {
      PCL_ERROR("[terramap::%s::computeTransformation] %s\n", reg_name_.c_str(), e.what());
      return;
    }
    final_transformation_ = transformation_ = icp_.getFinalTransformation();
    converged_ = icp_.hasConverged();
    nr_iterations_ = getResult().icp_iterations;
    icp_.transform(output);  // the base copied the source into it
  }

 private:
  RgbdIcp icp_;
};

}  // namespace terramap
