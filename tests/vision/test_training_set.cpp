// Tests of training-set generation (Zhou et al. 2012 §6.1): an exact synthetic case (labels,
// view and image bounds, occlusion, shared pixels), parameter and input errors, the overlay
// picture, and the shipped vehicle model on the real RELLIS-3D frame 000104 against its pixel
// labels (skipped when the shared data is absent).
#include "terramap/vision/training_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// Identity pose (LIDAR frame = camera frame, looking along +z), fx = fy = 100, 200 x 100.
CameraModel syntheticCamera() {
  CameraModel c;
  c.width = 200;
  c.height = 100;
  c.fx = c.fy = 100;
  c.cx = 100;
  c.cy = 50;
  return c;
}

struct Case {
  Scan scan;
  std::vector<float> height;
  void add(float x, float y, float z, float h) {
    scan.points.push_back(Point{x, y, z, 0.f});
    height.push_back(h);
  }
};

/// u = 100 + 100 x / z, v = 50 + 100 y / z.
Case syntheticCase() {
  Case c;
  c.add(0.f, 0.f, 5.f, 0.f);          // 0: (100, 50) d 5, ground
  c.add(1.f, 0.5f, 5.f, 2.f);         // 1: (120, 60) d 5, non-ground
  c.add(-1.f, 0.f, 5.f, 0.5f);        // 2: (80, 50) uncertain
  c.add(0.f, 0.f, -5.f, 0.f);         // 3: behind the camera
  c.add(10.f, 0.f, 5.f, 0.f);         // 4: u = 300, outside the image
  c.add(0.5f, -0.5f, 2.f, 0.f);       // 5: (125, 25) d 2, ground (near)
  c.add(1.25f, -1.25f, 5.f, 3.f);     // 6: (125, 25) d 5, non-ground, hidden by 5 (same pixel)
  c.add(1.4f, -1.25f, 5.f, 1.5f);     // 7: (128, 25) d 5, non-ground, 3 px from 5: kept
  c.add(1.35f, -1.25f, 5.f, -0.2f);   // 8: (127, 25) d 5, ground, 2 px from 5: hidden
  c.add(0.f, -1.f, 5.f, kNaN);        // 9: (100, 30) no height
  c.add(0.f, 0.f, 0.f, 0.f);          // 10: (0,0,0) no-return: never projected
  c.add(0.6f, -0.6f, 2.4f, 0.005f);   // 11: (125, 25) d 2.4, ground, within the margin of 5
  return c;
}

TEST(TrainingSet, SyntheticExact) {
  const Case c = syntheticCase();
  const TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), {});
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.in_view, 9u);
  EXPECT_EQ(r.no_height, 1u);
  EXPECT_EQ(r.uncertain, 1u);
  EXPECT_EQ(r.occluded, 2u);
  EXPECT_EQ(r.ground, 3u);
  EXPECT_EQ(r.non_ground, 2u);
  struct Want {
    int u, v, label;
    float depth;
    int32_t point;
  };
  const std::vector<Want> want = {{100, 50, 1, 5.f, 0},
                                  {120, 60, -1, 5.f, 1},
                                  {125, 25, 1, 2.f, 5},
                                  {128, 25, -1, 5.f, 7},
                                  {125, 25, 1, 2.4f, 11}};
  ASSERT_EQ(r.pixels.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(r.pixels[i].u, want[i].u);
    EXPECT_EQ(r.pixels[i].v, want[i].v);
    EXPECT_EQ(r.pixels[i].label, want[i].label);
    EXPECT_NEAR(r.pixels[i].depth, want[i].depth, 1e-5);
    EXPECT_EQ(r.pixels[i].point, want[i].point);
  }
  EXPECT_GE(r.ms, 0.0);
}

TEST(TrainingSet, OcclusionRadiusAndMargin) {
  const Case c = syntheticCase();
  TrainingSetParams p;
  p.occlusion_radius = 0;  // same pixel only: 8 (2 px away) comes back, 6 stays hidden
  TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(r.occluded, 1u);
  EXPECT_EQ(r.ground, 4u);
  EXPECT_EQ(r.non_ground, 2u);

  p.occlusion_radius = 3;  // 7 (3 px away) is hidden too
  r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(r.occluded, 3u);
  EXPECT_EQ(r.ground, 3u);
  EXPECT_EQ(r.non_ground, 1u);

  p.occlusion_radius = 2;
  p.occlusion_depth_margin = 3.5;  // 6 and 8 are 3 m behind 5: within the margin
  r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(r.occluded, 0u);
  EXPECT_EQ(r.ground, 4u);
  EXPECT_EQ(r.non_ground, 3u);

  p.occlusion_depth_margin = 0.0;  // 11 (0.4 m behind 5 in its pixel) is hidden as well
  r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(r.occluded, 3u);
  EXPECT_EQ(r.ground, 2u);
}

TEST(TrainingSet, GroundOccludedByObstaclesOnly) {
  // A road seen ahead: ground points 1 px apart in the image, each farther than the one below.
  // The plain test drops all but the nearest; by obstacles only, all are kept. A bumper (a
  // nearer non-ground point) still hides the ground beside it, and a non-ground point behind a
  // nearer ground point is still hidden.
  Case c;
  for (int k = 0; k < 6; ++k) {
    const float z = 10.f + 2.f * float(k);  // v = 50 + 100 * y / z = 70 - k
    c.add(0.f, (20.f - float(k)) * z / 100.f, z, 0.f);
  }
  c.add(-0.5f, 0.2f * 4.f, 4.f, 1.f);       // non-ground at (87.5 -> 88, 70) d 4
  c.add(-1.2f, 0.2f * 10.f, 10.f, 0.f);     // ground at (88, 70) d 10: behind the bumper
  c.add(0.4f, 0.21f * 16.f, 16.f, 2.f);     // non-ground at (102.5 -> 103, 71) d 16
  TrainingSetParams p;
  p.occlusion_radius = 3;
  TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  ASSERT_EQ(r.status, Status::kOk);
  const size_t plain_ground = r.ground;
  EXPECT_LE(plain_ground, 2u);
  p.ground_occluded_by_obstacles_only = true;
  r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.ground, 6u);        // the road, all of it; not the point behind the bumper
  EXPECT_EQ(r.non_ground, 1u);    // the bumper; the far obstacle is behind the nearer road
  EXPECT_EQ(r.occluded, 2u);
  for (const TrainingPixel& px : r.pixels) EXPECT_NE(px.point, 7) << "behind the bumper";
}

TEST(TrainingSet, ThresholdsFollowEq16) {
  Case c;
  c.add(0.f, 0.f, 5.f, 0.01f);   // = T2: ground
  c.add(0.f, 0.f, 6.f, 0.011f);  // just above T2: uncertain
  c.add(0.f, 0.f, 5.2f, 1.0f);   // = T1: non-ground
  TrainingSetParams p;
  p.occlusion_depth_margin = 10;
  const TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(r.ground, 1u);
  EXPECT_EQ(r.uncertain, 1u);
  EXPECT_EQ(r.non_ground, 1u);
}

TEST(TrainingSet, PurityDropsMixedNeighbourhoods) {
  // Row of ground points at v = 50 (u = 60..90, 1 px apart), one ground point at (150, 50)
  // surrounded by four uncertain points (a bush), one non-ground point among them.
  Case c;
  for (int k = 0; k <= 30; ++k) c.add((float(k) - 40.f) / 20.f, 0.f, 5.f, 0.f);  // u = 60 + k
  c.add(1.f, 0.f, 2.f, 0.f);                                                   // (150, 50) ground
  for (float dx : {-0.02f, 0.02f}) for (float dy : {-0.02f, 0.02f}) c.add(1.f + dx, dy, 2.f, 0.5f);
  c.add(1.f, 0.04f, 2.f, 2.f);                                                 // (150, 52) non-ground
  TrainingSetParams p;
  p.occlusion_radius = 0;
  p.purity_radius = 3;
  p.min_purity = 0.5;
  const TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.ground, 31u);   // the row survives (its ends see 4 of 4 neighbours ground)
  EXPECT_EQ(r.impure, 2u);    // the bush's ground point (1 of 6) and non-ground point (1 of 6)
  EXPECT_EQ(r.non_ground, 0u);
  EXPECT_EQ(r.in_view, r.no_height + r.uncertain + r.occluded + r.impure + r.ground + r.non_ground);
  for (const TrainingPixel& px : r.pixels) EXPECT_EQ(px.v, 50);
  p.purity_radius = 0;  // off: both kept
  const TrainingSetResult off = makeTrainingSet(c.scan, c.height, syntheticCamera(), p);
  EXPECT_EQ(off.ground, 32u);
  EXPECT_EQ(off.non_ground, 1u);
  EXPECT_EQ(off.impure, 0u);
  p.purity_radius = 201;
  EXPECT_THROW(p.validate(), Error);
  p.purity_radius = 3;
  p.min_purity = 1.5;
  EXPECT_THROW(p.validate(), Error);
}

TEST(TrainingSet, BorderPixelIsClamped) {
  Case c;
  c.add(4.985f, 2.485f, 5.f, 0.f);  // (199.7, 99.7): inside, rounds to 200 / 100 -> clamped
  const TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), {});
  ASSERT_EQ(r.pixels.size(), 1u);
  EXPECT_EQ(r.pixels[0].u, 199);
  EXPECT_EQ(r.pixels[0].v, 99);
}

TEST(TrainingSet, ValidateRejects) {
  EXPECT_NO_THROW(TrainingSetParams{}.validate());
  auto bad = [](auto mut) {
    TrainingSetParams p;
    mut(p);
    return p;
  };
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.occlusion_radius = -1; }).validate(), Error);
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.occlusion_radius = 21; }).validate(), Error);
  EXPECT_NO_THROW(bad([](TrainingSetParams& p) { p.occlusion_radius = 20; }).validate());
  EXPECT_NO_THROW(bad([](TrainingSetParams& p) { p.occlusion_radius = 0; }).validate());
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.occlusion_depth_margin = -0.1; }).validate(), Error);
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.occlusion_depth_margin = kNaN; }).validate(), Error);
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.tin.t1 = 0.01; }).validate(), Error);
  EXPECT_THROW(bad([](TrainingSetParams& p) { p.tin.t2 = kNaN; }).validate(), Error);
  // makeTrainingSet validates too.
  const Case c = syntheticCase();
  EXPECT_THROW(makeTrainingSet(c.scan, c.height, syntheticCamera(),
                               bad([](TrainingSetParams& p) { p.occlusion_radius = 50; })),
               Error);
  CameraModel cam = syntheticCamera();
  cam.fx = 0;
  EXPECT_THROW(makeTrainingSet(c.scan, c.height, cam, {}), Error);
}

TEST(TrainingSet, HeightSizeMismatchThrows) {
  Case c = syntheticCase();
  c.height.pop_back();
  EXPECT_THROW(makeTrainingSet(c.scan, c.height, syntheticCamera(), {}), Error);
  EXPECT_THROW(makeTrainingSet(c.scan, {}, syntheticCamera(), {}), Error);
}

TEST(TrainingSet, NoPointInViewFails) {
  Case c;
  c.add(0.f, 0.f, -5.f, 0.f);  // behind
  c.add(10.f, 0.f, 5.f, 0.f);  // outside
  c.add(0.f, 0.f, 0.f, 0.f);   // no-return
  TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), {});
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.message, "no LIDAR point in view");
  EXPECT_EQ(r.in_view, 0u);
  EXPECT_TRUE(r.pixels.empty());
  r = makeTrainingSet(Scan{}, {}, syntheticCamera(), {});
  EXPECT_EQ(r.status, Status::kFailed);

  // In view but nothing labelled: ok, no pixels.
  Case u;
  u.add(0.f, 0.f, 5.f, 0.5f);
  r = makeTrainingSet(u.scan, u.height, syntheticCamera(), {});
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.in_view, 1u);
  EXPECT_EQ(r.uncertain, 1u);
  EXPECT_TRUE(r.pixels.empty());
}

// ---- overlay ------------------------------------------------------------------------------

TEST(TrainingOverlay, ColoursAtPixelsInputUntouched) {
  const Case c = syntheticCase();
  const TrainingSetResult r = makeTrainingSet(c.scan, c.height, syntheticCamera(), {});
  const cv::Mat img(100, 200, CV_8UC3, cv::Scalar(50, 60, 70));
  const cv::Mat before = img.clone();
  const cv::Mat ov = drawTrainingOverlay(img, r.pixels, 1);
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);  // input untouched
  ASSERT_EQ(ov.size(), img.size());
  ASSERT_EQ(ov.type(), CV_8UC3);
  EXPECT_NE(ov.data, img.data);
  const cv::Vec3b green(0, 255, 0), red(0, 0, 255), grey(50, 60, 70);
  EXPECT_EQ(ov.at<cv::Vec3b>(50, 100), green);
  EXPECT_EQ(ov.at<cv::Vec3b>(51, 101), green);  // radius 1: a 3 x 3 square
  EXPECT_EQ(ov.at<cv::Vec3b>(49, 99), green);
  EXPECT_EQ(ov.at<cv::Vec3b>(52, 100), grey);
  EXPECT_EQ(ov.at<cv::Vec3b>(50, 102), grey);
  EXPECT_EQ(ov.at<cv::Vec3b>(60, 120), red);
  EXPECT_EQ(ov.at<cv::Vec3b>(61, 119), red);
  EXPECT_EQ(ov.at<cv::Vec3b>(25, 125), green);
  EXPECT_EQ(ov.at<cv::Vec3b>(25, 128), red);
  EXPECT_EQ(ov.at<cv::Vec3b>(50, 80), grey);  // uncertain point: not drawn
  EXPECT_EQ(ov.at<cv::Vec3b>(30, 100), grey);  // no-height point: not drawn
  // Exactly the drawn squares changed: 5 squares of 9, two of them identical (125, 25).
  cv::Mat diff;
  cv::absdiff(ov, img, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff), 4 * 9);

  // Radius 0: single pixels.
  const cv::Mat ov0 = drawTrainingOverlay(img, r.pixels, 0);
  EXPECT_EQ(ov0.at<cv::Vec3b>(50, 100), green);
  EXPECT_EQ(ov0.at<cv::Vec3b>(51, 101), grey);
}

TEST(TrainingOverlay, NearestOnTopClippedAndErrors) {
  const cv::Mat img(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  // Same pixel: a near ground point listed first, a far non-ground point second.
  std::vector<TrainingPixel> px = {{5, 5, 1, 2.f, 0}, {5, 5, -1, 9.f, 1}, {0, 9, -1, 1.f, 2}};
  const cv::Mat ov = drawTrainingOverlay(img, px, 2);
  EXPECT_EQ(ov.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(ov.at<cv::Vec3b>(9, 0), cv::Vec3b(0, 0, 255));  // corner square clipped
  EXPECT_EQ(ov.at<cv::Vec3b>(7, 2), cv::Vec3b(0, 0, 255));
  const cv::Mat grey(10, 10, CV_8UC1, cv::Scalar(7));
  const cv::Mat og = drawTrainingOverlay(grey, px, 0);
  EXPECT_EQ(og.type(), CV_8UC3);
  EXPECT_EQ(og.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 7, 7));
  EXPECT_EQ(og.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 255, 0));
  EXPECT_THROW(drawTrainingOverlay(cv::Mat(), px), Error);
  EXPECT_THROW(drawTrainingOverlay(cv::Mat(10, 10, CV_32FC3), px), Error);
  EXPECT_THROW(drawTrainingOverlay(img, px, -1), Error);
}

// ---- real data: RELLIS-3D frame 000104 ----------------------------------------------------

TEST(TrainingSetReal, Rellis000104AgreesWithPixelLabels) {
  TERRAMAP_REQUIRE_SHARED(scan_path, "rellis3d_000104/000104.bin");
  TERRAMAP_REQUIRE_SHARED(truth_path, "rellis3d_000104/frame000104-1581624663_149.png");
  const Scan scan = io::readScan(scan_path);
  const GroundModel model =
      GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  const GroundResult g = runGround(scan, model);
  ASSERT_EQ(g.status, Status::kOk) << g.message;
  const CameraModel cam =
      io::readCalibrationYaml(TERRAMAP_SOURCE_DIR "/data/calib/rellis3d_000104.yaml");

  const TrainingSetParams params;
  const TrainingSetResult r = makeTrainingSet(scan, g.height, cam, params);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.in_view, r.no_height + r.uncertain + r.occluded + r.impure + r.ground + r.non_ground);
  EXPECT_EQ(r.pixels.size(), r.ground + r.non_ground);
  EXPECT_GT(r.ground, 0u);
  EXPECT_GT(r.non_ground, 0u);
  for (const TrainingPixel& p : r.pixels) {
    ASSERT_TRUE(p.u >= 0 && p.u < cam.width && p.v >= 0 && p.v < cam.height);
    ASSERT_EQ(p.label, tinThreeWay(g.height[size_t(p.point)], params.tin));
  }

  const cv::Mat truth = cv::imread(truth_path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(truth.empty()) << truth_path;
  ASSERT_EQ(truth.type(), CV_8UC1);
  ASSERT_EQ(truth.cols, cam.width);
  ASSERT_EQ(truth.rows, cam.height);
  const std::set<int> ground_ids = {1, 3, 10, 23, 31, 33};
  size_t compared = 0, agree = 0, tg = 0, tn = 0, gg = 0, nn = 0;
  for (const TrainingPixel& p : r.pixels) {
    const int id = truth.at<uint8_t>(p.v, p.u);
    if (id == 0 || id == 7) continue;  // void, sky
    const bool truth_ground = ground_ids.count(id) > 0;
    ++compared;
    (truth_ground ? tg : tn)++;
    const bool ok = truth_ground == (p.label > 0);
    if (ok) {
      ++agree;
      (truth_ground ? gg : nn)++;
    }
  }
  ASSERT_GT(compared, 0u);
  const double agreement = double(agree) / double(compared);
  std::printf(
      "rellis 000104 training set: in_view %zu, no_height %zu, uncertain %zu, occluded %zu, "
      "ground %zu, non_ground %zu, %.1f ms\n"
      "  against pixel labels: compared %zu (truth ground %zu, non-ground %zu), agree %zu "
      "(ground %zu, non-ground %zu): agreement %.4f\n",
      r.in_view, r.no_height, r.uncertain, r.occluded, r.ground, r.non_ground, r.ms, compared, tg,
      tn, agree, gg, nn, agreement);
  EXPECT_GE(agreement, 0.85);

  // Overlay on the real image (when the picture is there): same size, BGR.
  const std::string jpg = testing::sharedData("rellis3d_000104/frame000104-1581624663_149.jpg");
  if (!jpg.empty()) {
    const cv::Mat bgr = cv::imread(jpg, cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty());
    const cv::Mat ov = drawTrainingOverlay(bgr, r.pixels);
    EXPECT_EQ(ov.size(), bgr.size());
    EXPECT_EQ(ov.type(), CV_8UC3);
  }
}

}  // namespace
}  // namespace terramap
