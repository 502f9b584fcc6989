// The PCL plugins over the PCL-free core: ColumnMinFilter for every point type without a copy
// of the cloud (the same minima as ColumnGrid over a Scan, for XYZ, XYZI, XYZRGB, PointNormal),
// and GroundSegmentation, the main algorithm as a pcl::PCLBase returning ground indices (the
// labels GroundEstimator gives the same points).
#include <gtest/gtest.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/filters/column_min_filter.hpp"
#include "terramap/filters/ground_segmentation.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

/// A hilly plane with boxes, a few invalid points, and its Scan twin.
Scan terrain(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-20.f, 20.f), h(0.f, 1.f);
  Scan s;
  for (size_t k = 0; k < n; ++k) {
    const float x = u(rng), y = u(rng);
    float z = -1.7f + 0.03f * x + 0.02f * y;
    if (std::fmod(std::fabs(x), 8.f) < 1.5f && std::fmod(std::fabs(y), 8.f) < 1.5f) z += 1.5f * h(rng);  // boxes
    s.points.push_back({x, y, z, h(rng)});
  }
  s.points[5] = {0.f, 0.f, 0.f, 0.f};                    // a no-return
  s.points[9].x = std::numeric_limits<float>::quiet_NaN();  // a NaN
  return s;
}

template <class PointT>
typename pcl::PointCloud<PointT>::Ptr cloudOf(const Scan& s) {
  auto c = std::make_shared<pcl::PointCloud<PointT>>();
  for (const Point& p : s.points) {
    PointT q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    c->push_back(q);
  }
  return c;
}

template <class PointT>
pcl::Indices minimaOf(const Scan& s, const std::shared_ptr<pcl::Indices>& subset) {
  ColumnMinFilter<PointT> f;
  f.setInputCloud(cloudOf<PointT>(s));
  if (subset) f.setIndices(subset);
  f.setColumnSize(0.5);
  pcl::Indices out;
  f.filter(out);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(PclPlugins, ColumnMinFilterOfEveryPointTypeIsTheGridsMinima) {
  const Scan s = terrain(20000, 3);
  ColumnGrid g;
  g.build(s, ColumnGridParams{});
  pcl::Indices want(g.minima().begin(), g.minima().end());
  std::sort(want.begin(), want.end());
  EXPECT_GT(want.size(), 1000u);
  EXPECT_EQ(minimaOf<pcl::PointXYZ>(s, nullptr), want);
  EXPECT_EQ(minimaOf<pcl::PointXYZI>(s, nullptr), want);
  EXPECT_EQ(minimaOf<pcl::PointXYZRGB>(s, nullptr), want);    // 32-byte points, colour after xyz
  EXPECT_EQ(minimaOf<pcl::PointNormal>(s, nullptr), want);    // 48-byte points
  // Through indices: the view reads the selected points in place.
  auto subset = std::make_shared<pcl::Indices>();
  Scan sub;
  for (size_t k = 0; k < s.size(); k += 2) {
    subset->push_back(int(k));
    sub.points.push_back(s.points[k]);
  }
  g.build(sub, ColumnGridParams{});
  pcl::Indices want_sub;
  for (int32_t m : g.minima()) want_sub.push_back((*subset)[size_t(m)]);
  std::sort(want_sub.begin(), want_sub.end());
  EXPECT_EQ(minimaOf<pcl::PointXYZ>(s, subset), want_sub);
  EXPECT_EQ(minimaOf<pcl::PointXYZRGBA>(s, subset), want_sub);
}

TEST(PclPlugins, ColumnGridOverAViewEqualsTheGridOverACopy) {
  const Scan s = terrain(5000, 8);
  const auto cloud = cloudOf<pcl::PointXYZRGB>(s);
  ColumnGrid a, b;
  a.build(s, ColumnGridParams{});
  b.build(PointView(&(*cloud)[0].x, sizeof(pcl::PointXYZRGB), cloud->size()), ColumnGridParams{});
  EXPECT_EQ(a.minima(), b.minima());
  EXPECT_EQ(a.columnOfPoint(), b.columnOfPoint());
  EXPECT_EQ(a.numValidPoints(), s.size() - 2);
}

GroundModel vehicleModel() {
  return GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model"));
}

TEST(PclPlugins, GroundSegmentationGivesTheEstimatorsGround) {
  const Scan s = terrain(30000, 5);
  GroundEstimator est(vehicleModel());
  const GroundResult& want = est.run(s);
  ASSERT_EQ(want.status, Status::kOk) << want.message;
  pcl::Indices want_ground;
  for (size_t k = 0; k < s.size(); ++k)
    if (want.labels[k] == 1) want_ground.push_back(int(k));
  EXPECT_GT(want_ground.size(), s.size() / 2);

  GroundSegmentation<pcl::PointXYZ> seg;
  EXPECT_THROW(seg.getModel(), Error);
  seg.setModel(vehicleModel());
  pcl::Indices ground;
  EXPECT_THROW(seg.extract(ground), Error);  // no input
  seg.setInputCloud(cloudOf<pcl::PointXYZ>(s));
  seg.extract(ground);
  EXPECT_EQ(ground, want_ground);
  EXPECT_EQ(seg.getResult().ground, want.ground);
  EXPECT_EQ(seg.getModel().name, "vehicle");
  // Again on the same object (the estimator's buffers reused), through indices.
  auto half = std::make_shared<pcl::Indices>();
  for (size_t k = 0; k < s.size() / 2; ++k) half->push_back(int(k));
  seg.setIndices(half);
  seg.extract(ground);
  for (auto i : ground) EXPECT_LT(size_t(i), s.size() / 2);
  EXPECT_EQ(seg.getResult().labels.size(), half->size());
  // Settings changed with the model: a higher threshold gives at least as much ground.
  GroundParams p = vehicleModel().params;
  p.ground_above = 1.0;
  GroundSegmentation<pcl::PointXYZI> loose;
  loose.setModel(vehicleModel(), p);
  loose.setInputCloud(cloudOf<pcl::PointXYZI>(s));
  pcl::Indices more;
  loose.extract(more);
  EXPECT_GE(more.size(), want_ground.size());
  p.ground_above = -1;
  EXPECT_THROW(loose.setModel(vehicleModel(), p), Error);
  // A cloud without ground seeds: the pipeline's reason.
  GroundSegmentation<pcl::PointXYZ> none;
  none.setModel(vehicleModel());
  none.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(3, 1, pcl::PointXYZ(0, 0, 0)));
  const std::string msg = testing::errorOf([&] { none.extract(ground); });
  EXPECT_NE(msg.find("GroundSegmentation: "), std::string::npos) << msg;
}

}  // namespace
}  // namespace terramap
