// The ground pipeline with seed vetting by the simple morphological filter (airborne scans).
#include <gtest/gtest.h>

#include "terramap/core/error.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

// Airborne-like scene: ground at z = 0 on a 1 m lattice over 80 x 80 m, with a 20 x 20 m flat
// roof 10 m up (no wall points, as seen from above) in the middle.
Scan roofScene() {
  Scan s;
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 80; ++j) {
      const float x = float(i) + 0.3f, y = float(j) + 0.6f;
      const bool roof = i >= 30 && i < 50 && j >= 30 && j < 50;
      s.points.push_back({x, y, roof ? 10.f : 0.f, 0.f});
    }
  return s;
}

// The shipped airborne model with every column minimum accepted by the SVM and the other seed
// checks off, so the morphological filter alone decides.
GroundModel acceptAll() {
  GroundModel m = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/airborne.model"));
  m.params.decision_threshold = -1e30;
  m.params.densify_cell = 0;
  m.params.low_outlier_radius = 0;
  m.params.seed_radius = 0;
  m.params.smrf_window = 0;
  return m;
}

TEST(GroundSmrf, RoofSeedsAreDroppedAndTheRoofIsNonGround) {
  const Scan s = roofScene();
  GroundModel m = acceptAll();
  {
    GroundEstimator off(m);  // every roof minimum is a seed: the roof is "ground"
    const GroundResult& r = off.run(s);
    ASSERT_EQ(r.status, Status::kOk);
    EXPECT_EQ(r.ground, s.size());
  }
  m.params.smrf_window = 18;
  m.params.smrf_slope = 0.15;
  GroundEstimator on(m);
  const GroundResult& r = on.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seeds_dropped, 400u);
  for (size_t k = 0; k < s.size(); ++k)
    ASSERT_EQ(r.labels[k], s.points[k].z > 1 ? uint32_t(kNonGround) : uint32_t(kGround)) << k;
}

TEST(GroundSmrf, LowOutlierIsLeftOutOfTheFilterSurface) {
  // A multipath return 20 m below the ground in one column: with the low-outlier check it is
  // left out of the filter's surface and dropped as a seed, so it is non-ground and every other
  // point keeps its label. Without the check it is a seed, a TIN vertex, and "ground".
  Scan s = roofScene();
  const size_t pit = 10 + 10 * 80;
  s.points[pit].z = -20.f;
  GroundModel m = acceptAll();
  m.params.smrf_window = 18;
  m.params.ground_below = 0.5;
  m.params.low_outlier_radius = 3;
  m.params.low_outlier_depth = 1;
  GroundEstimator est(m);
  const GroundResult& r = est.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seeds_dropped, 401u);  // the roof and the pit
  for (size_t k = 0; k < s.size(); ++k)
    ASSERT_EQ(r.labels[k], (k == pit || s.points[k].z > 1) ? uint32_t(kNonGround) : uint32_t(kGround)) << k;
  m.params.low_outlier_radius = 0;
  GroundEstimator off(m);
  const GroundResult& r2 = off.run(s);
  EXPECT_EQ(r2.labels[pit], uint32_t(kGround));
}

TEST(GroundSmrf, ParamsValidatedAndModelFileRoundTrip) {
  GroundModel m = acceptAll();
  m.params.smrf_window = 0.5;  // below the 1 m column
  EXPECT_THROW(m.params.validate(), Error);
  m.params.smrf_window = 18;
  m.params.smrf_slope = 0;
  EXPECT_THROW(m.params.validate(), Error);
  m.params.smrf_slope = 0.2;
  m.params.validate();
  const GroundModel r = GroundModel::deserialize(m.serialize());
  EXPECT_EQ(r.params.smrf_window, 18);
  EXPECT_EQ(r.params.smrf_slope, 0.2);
  // A model file without the keys (older files, the vehicle model) keeps the filter off.
  std::string text = m.serialize();
  for (const char* key : {"smrf_window", "smrf_slope"}) {
    const size_t at = text.find(std::string("\n") + key + " ");
    ASSERT_NE(at, std::string::npos) << key;
    text.erase(at + 1, text.find('\n', at + 1) - at);
  }
  EXPECT_EQ(GroundModel::deserialize(text).params.smrf_window, 0);
  EXPECT_EQ(GroundParams{}.smrf_window, 0);
}

TEST(GroundRealData, AirborneModelOnTheSharedIsprsSamples) {
  // The shipped airborne setting (chosen by leave-one-out, scripts/airborne-loo) on the 7 shared
  // ISPRS filter-test samples: measured 9.85, 1.60, 1.70, 3.45, 2.43, 3.61, 2.17 % total error,
  // mean 3.54 %, with the TIN densification voted over 4 grid phases (3 of 4; one grid gave
  // 3.68 - 4.11 % as its phase moved, samp31 1.63 - 4.36 %). The test allows a little slack on
  // each, and holds the mean under 3.8 %.
  TERRAMAP_REQUIRE_SHARED(folder, "isprs_filter_test");
  const GroundModel m = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/airborne.model"));
  const std::vector<std::pair<const char*, double>> expect{{"11", 0.105}, {"21", 0.020}, {"31", 0.020}, {"41", 0.040},
                                                           {"51", 0.030}, {"61", 0.040}, {"71", 0.026}};
  GroundEstimator est(m);
  double mean = 0;
  for (const auto& [s, bound] : expect) {
    const std::string all = folder + "/samp" + s + "-utm.pcd";
    const Scan scan = io::readScan(all);
    const std::vector<uint32_t> truth = io::readGroundPointList(all, folder + "/samp" + s + "-utm-ground.pcd");
    const GroundResult& r = est.run(scan);
    ASSERT_EQ(r.status, Status::kOk) << s;
    const double e = binaryMetrics(r.labels, truth).totalError();
    EXPECT_LT(e, bound) << "samp" << s;
    mean += e / double(expect.size());
  }
  EXPECT_LT(mean, 0.038);
}

}  // namespace
}  // namespace terramap
