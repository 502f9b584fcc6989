// Tracker (Yi, Song & Cho 2014 §3.3, Algorithm 1, eq. 4) and path maps (Algorithm 2) on hand-made
// blobs with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "terramap/core/error.hpp"
#include "terramap/observe/path_map.hpp"
#include "terramap/observe/tracker.hpp"

namespace {

using namespace terramap;
using namespace terramap;

Blob blob(int x, int y, int w = 20, int h = 40) {
  Blob b;
  b.box = cv::Rect(x, y, w, h);
  b.area = 0.8 * w * h;
  b.centroid = cv::Point2f(x + 0.5f * w, y + 0.5f * h);
  b.fill = 0.8;
  return b;
}

TEST(Tracker, ParallelObjectsKeepTheirIds) {
  Tracker tr;
  for (int t = 0; t < 20; ++t) {
    const TrackerResult r = tr.update(t, {blob(10 + 4 * t, 50), blob(10 + 4 * t, 150)});
    EXPECT_EQ(r.status, Status::kOk);
    ASSERT_EQ(r.blob_object.size(), 2u);
    EXPECT_EQ(r.blob_object[0], 1) << t;
    EXPECT_EQ(r.blob_object[1], 2) << t;
    EXPECT_EQ(r.created, t == 0 ? 2u : 0u);
    EXPECT_EQ(r.matched, t == 0 ? 0u : 2u);
    EXPECT_EQ(r.active, 2u);
  }
  ASSERT_EQ(tr.objects().size(), 2u);
  const TrackedObject& a = tr.objects()[0];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.observations, 20);
  ASSERT_EQ(a.path.size(), 20u);
  ASSERT_EQ(a.frames.size(), 20u);
  // Path point = bottom centre of the box.
  EXPECT_FLOAT_EQ(a.path[0].x, 20.f);
  EXPECT_FLOAT_EQ(a.path[0].y, 90.f);
  EXPECT_FLOAT_EQ(a.path[19].x, 10 + 4 * 19 + 10.f);
  EXPECT_EQ(a.first_frame, 0);
  EXPECT_EQ(a.last_frame, 19);
  EXPECT_EQ(a.box, cv::Rect(10 + 4 * 19, 50, 20, 40));
  EXPECT_NEAR(a.velocity.x, 4.f, 1e-4);
  EXPECT_FLOAT_EQ(tr.objects()[1].path[5].y, 190.f);
  EXPECT_EQ(tr.find(2)->id, 2);
  EXPECT_EQ(tr.find(3), nullptr);
  EXPECT_EQ(tr.find(0), nullptr);
}

TEST(Tracker, CrossingObjectsFollowTheirVelocity) {
  // A walks right, B walks left 6 px lower, 10 px a frame each; they cross between frames 8 and
  // 9. Each blob list is given in a swapped order half of the time. Without the constant-velocity
  // prediction the ids would swap at frame 9: B's blob is 7.8 px from A's last box, A's own 10 px.
  Tracker tr;
  for (int t = 0; t < 21; ++t) {
    const Blob a = blob(20 + 10 * t, 60), b = blob(185 - 10 * t, 66);
    const bool swap = t % 2;
    const TrackerResult r = swap ? tr.update(t, {b, a}) : tr.update(t, {a, b});
    EXPECT_EQ(r.blob_object[swap ? 1 : 0], 1) << "frame " << t;
    EXPECT_EQ(r.blob_object[swap ? 0 : 1], 2) << "frame " << t;
  }
  ASSERT_EQ(tr.objects().size(), 2u);
  EXPECT_EQ(tr.objects()[0].observations, 21);
  EXPECT_LT(tr.objects()[0].path.front().x, tr.objects()[0].path.back().x);  // A went right
  EXPECT_GT(tr.objects()[1].path.front().x, tr.objects()[1].path.back().x);  // B went left
}

TEST(Tracker, OneBlobPerObjectAndNewObjects) {
  Tracker tr;
  tr.update(0, {blob(100, 100)});
  // Two blobs near the object: the nearer one joins it, the other starts object 2.
  TrackerResult r = tr.update(1, {blob(108, 100), blob(102, 101)});
  EXPECT_EQ(r.blob_object[1], 1);
  EXPECT_EQ(r.blob_object[0], 2);
  EXPECT_EQ(r.created, 1u);
  // Far away, or much larger: not the same object.
  r = tr.update(2, {blob(400, 300), blob(102, 100, 60, 120)});
  EXPECT_EQ(r.matched, 0u);
  EXPECT_EQ(r.created, 2u);
  EXPECT_EQ(r.blob_object[0], 3);
  EXPECT_EQ(r.blob_object[1], 4);
  EXPECT_EQ(tr.objects().size(), 4u);
  // No blobs at all: nothing matched, nothing created.
  r = tr.update(3, {});
  EXPECT_EQ(r.matched + r.created, 0u);
  EXPECT_TRUE(r.blob_object.empty());
}

TEST(Tracker, FinishedAfterMaxMissed) {
  TrackerParams p;
  p.max_missed = 3;
  Tracker tr(p);
  for (int t = 0; t < 5; ++t) tr.update(t, {blob(100 + 5 * t, 100)});
  // Missing for 3 frames (= max_missed) keeps the object; it is found again where it should be.
  for (int t = 5; t < 8; ++t) EXPECT_EQ(tr.update(t, {}).finished, 0u);
  EXPECT_EQ(tr.objects()[0].missed, 3);
  TrackerResult r = tr.update(8, {blob(140, 100)});
  EXPECT_EQ(r.blob_object[0], 1);
  EXPECT_EQ(tr.objects()[0].missed, 0);
  EXPECT_EQ(tr.objects()[0].observations, 6);
  // Missing for 4 frames finishes it; a blob at its predicted place is then a new object.
  for (int t = 9; t < 12; ++t) EXPECT_EQ(tr.update(t, {}).finished, 0u);
  r = tr.update(12, {});
  EXPECT_EQ(r.finished, 1u);
  EXPECT_EQ(r.active, 0u);
  EXPECT_TRUE(tr.objects()[0].finished);
  r = tr.update(13, {blob(165, 100)});
  EXPECT_EQ(r.blob_object[0], 2);
  EXPECT_EQ(tr.objects()[0].observations, 6);
}

TEST(Tracker, DueEveryTObservations) {
  TrackerParams p;
  p.extract_every = 5;
  Tracker tr(p);
  std::vector<int> due_frames;
  for (int t = 0; t < 23; ++t) {
    // Object 1 is skipped at frame 7, so its 5th, 10th, ... observations fall on frames 4, 10, ...
    std::vector<Blob> b;
    if (t != 7) b.push_back(blob(50 + 2 * t, 50));
    const TrackerResult r = tr.update(t, b);
    if (!r.due.empty()) {
      EXPECT_EQ(r.due.size(), 1u);
      EXPECT_EQ(r.due[0], 1);
      due_frames.push_back(t);
    }
  }
  EXPECT_EQ(due_frames, (std::vector<int>{4, 10, 15, 20}));
  p.extract_every = 1;
  Tracker every(p);
  EXPECT_EQ(every.update(0, {blob(0, 0)}).due, std::vector<int>{1});
}

TEST(Tracker, VotesAccumulate) {
  Tracker tr;
  for (int t = 0; t < 10; ++t) tr.update(t, {blob(10 + 3 * t, 50), blob(300 - 3 * t, 200)}, {1.0, t < 3 ? 1.0 : -1.0});
  EXPECT_DOUBLE_EQ(tr.objects()[0].vote, 10.0);
  EXPECT_DOUBLE_EQ(tr.objects()[1].vote, 3.0 - 7.0);
  // Without votes the sums stay.
  tr.update(10, {blob(40, 50)});
  EXPECT_DOUBLE_EQ(tr.objects()[0].vote, 10.0);
  EXPECT_EQ(tr.objects()[0].observations, 11);
}

TEST(Tracker, BadInput) {
  Tracker tr;
  EXPECT_THROW(tr.update(0, {blob(0, 0), blob(50, 50)}, {1.0}), Error);
  EXPECT_THROW(tr.update(-1, {}), Error);
  tr.update(0, {blob(0, 0)});
  EXPECT_THROW(tr.update(0, {blob(0, 0)}), Error);  // frames must increase
  EXPECT_EQ(tr.objects()[0].observations, 1);
  TrackerParams p;
  p.max_size_ratio = 0.5;
  EXPECT_THROW(Tracker{p}, Error);
  p = TrackerParams{};
  p.extract_every = 0;
  EXPECT_THROW(Tracker{p}, Error);
  p = TrackerParams{};
  p.max_centre_distance = 0;
  EXPECT_THROW(Tracker{p}, Error);
}

TrackedObject track(int id, int n, double vote, cv::Point2f from, cv::Point2f step) {
  TrackedObject o;
  o.id = id;
  for (int k = 0; k < n; ++k) {
    o.path.push_back(from + float(k) * step);
    o.frames.push_back(k);
  }
  o.observations = n;
  o.vote = vote;
  return o;
}

TEST(PathMaps, HumanDrawsIntoTheSidewalkOnly) {
  const cv::Size size(200, 100);
  const std::vector<TrackedObject> objs = {track(1, 30, 12, cv::Point2f(10, 50), cv::Point2f(5, 0))};
  const PathMaps m = extractPaths(objs, size, PathParams{});
  EXPECT_EQ(m.humans, 1u);
  EXPECT_EQ(m.vehicles + m.noise + m.undecided, 0u);
  ASSERT_EQ(m.sidewalk.size(), size);
  ASSERT_EQ(m.sidewalk.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(m.road), 0);
  // One-pixel line from x 10 to 155 on row 50.
  EXPECT_EQ(m.sidewalk_pixels, 146u);
  EXPECT_EQ(cv::countNonZero(m.sidewalk.row(50)), 146);
  EXPECT_EQ(m.sidewalk.at<uchar>(50, 10), 255);
  EXPECT_EQ(m.sidewalk.at<uchar>(50, 9), 0);
  EXPECT_NEAR(m.sidewalk_span, 145.0 / std::hypot(199.0, 99.0), 1e-9);
  EXPECT_EQ(m.road_span, 0.0);
  EXPECT_TRUE(m.sidewalkUsable(PathParams{}));  // 0.65 >= 0.4
  EXPECT_FALSE(m.roadUsable(PathParams{}));
}

TEST(PathMaps, FewObservationsAreNoiseAndVotesDecide) {
  const cv::Size size(200, 100);
  const std::vector<TrackedObject> objs = {
      track(1, 29, 29, cv::Point2f(10, 10), cv::Point2f(1, 1)),   // < M = 30: noise
      track(2, 40, -5, cv::Point2f(0, 90), cv::Point2f(2, 0)),    // vehicle
      track(3, 35, 0, cv::Point2f(0, 20), cv::Point2f(2, 0)),     // undecided
      track(4, 31, 1, cv::Point2f(199, 0), cv::Point2f(0, 0)),    // a human standing still: one pixel
  };
  const PathMaps m = extractPaths(objs, size, PathParams{});
  EXPECT_EQ(m.noise, 1u);
  EXPECT_EQ(m.vehicles, 1u);
  EXPECT_EQ(m.undecided, 1u);
  EXPECT_EQ(m.humans, 1u);
  EXPECT_EQ(m.road_pixels, 79u);  // x 0 .. 78 on row 90
  EXPECT_EQ(cv::countNonZero(m.road.row(90)), 79);
  EXPECT_EQ(m.sidewalk_pixels, 1u);
  EXPECT_EQ(m.sidewalk.at<uchar>(0, 199), 255);
  EXPECT_EQ(m.sidewalk_span, 0.0);
  EXPECT_EQ(cv::countNonZero(m.sidewalk(cv::Rect(0, 0, 150, 100))), 0);  // nothing of the noise track
  // A vote share threshold makes the weak human (1 / 31) undecided.
  PathParams p;
  p.min_vote_share = 0.1;
  const PathMaps strict = extractPaths(objs, size, p);
  EXPECT_EQ(strict.humans, 0u);
  EXPECT_EQ(strict.undecided, 2u);
  EXPECT_EQ(strict.sidewalk_pixels, 0u);
  // M = 20 takes the diagonal track in.
  p = PathParams{};
  p.min_observations = 20;
  EXPECT_EQ(extractPaths(objs, size, p).humans, 2u);
}

TEST(PathMaps, SpanOfCornerToCornerIsOne) {
  const cv::Size size(100, 50);
  const std::vector<TrackedObject> objs = {
      track(1, 30, -30, cv::Point2f(0, 0), cv::Point2f(99.f / 29, 49.f / 29))};
  PathParams p;
  p.line_thickness = 3;
  const PathMaps m = extractPaths(objs, size, p);
  EXPECT_NEAR(m.road_span, 1.0, 1e-9);
  EXPECT_TRUE(m.roadUsable(p));
  EXPECT_GT(m.road_pixels, 250u);  // thick line
  p.min_span = 1.0;
  EXPECT_TRUE(m.roadUsable(p));
  // A short track is not usable at the paper's 0.4.
  const PathMaps s = extractPaths({track(1, 30, 3, cv::Point2f(10, 10), cv::Point2f(1, 0))}, size, PathParams{});
  EXPECT_NEAR(s.sidewalk_span, 29.0 / std::hypot(99.0, 49.0), 1e-9);
  EXPECT_FALSE(s.sidewalkUsable(PathParams{}));
}

TEST(PathMaps, PictureAndBadInput) {
  const cv::Size size(60, 40);
  const PathMaps m = extractPaths({track(1, 30, 3, cv::Point2f(0, 5), cv::Point2f(1, 0)),
                                   track(2, 30, -3, cv::Point2f(0, 30), cv::Point2f(1, 0))},
                                  size, PathParams{});
  const cv::Mat img(size, CV_8UC3, cv::Scalar(10, 10, 10));
  const cv::Mat pic = drawPathMaps(img, m);
  EXPECT_EQ(pic.at<cv::Vec3b>(5, 10), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(pic.at<cv::Vec3b>(30, 10), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(pic.at<cv::Vec3b>(20, 10), cv::Vec3b(10, 10, 10));
  EXPECT_EQ(img.at<cv::Vec3b>(5, 10), cv::Vec3b(10, 10, 10));  // input untouched
  EXPECT_THROW(drawPathMaps(cv::Mat(), m), Error);
  EXPECT_THROW(drawPathMaps(cv::Mat(20, 20, CV_8UC3), m), Error);
  EXPECT_THROW(extractPaths({}, cv::Size(0, 10), PathParams{}), Error);
  PathParams p;
  p.min_observations = 0;
  EXPECT_THROW(extractPaths({}, size, p), Error);
  const PathMaps none = extractPaths({}, size, PathParams{});
  EXPECT_EQ(none.sidewalk_pixels + none.road_pixels, 0u);
  EXPECT_EQ(none.sidewalk.size(), size);
}

}  // namespace
