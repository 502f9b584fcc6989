// MotionDetector (Yi, Song & Cho 2014 §3.1): MOG2 with shadows, morphology, components and the size
// filter on synthetic frames (a moving rectangle over a textured static background, a darker
// shadow beside it); then detection and tracking on the real PETS 2009 video.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "terramap/core/error.hpp"
#include "terramap/observe/motion.hpp"
#include "terramap/observe/tracker.hpp"
#include "test_util.hpp"

namespace {

using namespace terramap;
using namespace terramap;

/// A textured static background with a mover and its shadow.
struct Scene {
  cv::Mat background;
  cv::RNG rng{12345};
  explicit Scene(cv::Size size = cv::Size(320, 240)) {
    background.create(size, CV_8UC3);
    cv::randu(background, cv::Scalar::all(60), cv::Scalar::all(200));
    cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);  // texture, no salt-and-pepper
  }
  /// The mover's box at frame t (30x60, 6 px/frame to the right from x = 20).
  static cv::Rect moverBox(int t) { return cv::Rect(20 + 6 * t, 120, 30, 60); }
  /// The shadow: 30x20 to the right of the mover's bottom (background at 60 % brightness).
  static cv::Rect shadowBox(int t) {
    const cv::Rect m = moverBox(t);
    return cv::Rect(m.x + m.width, m.y + m.height - 20, 30, 20);
  }
  cv::Mat frame(int t, bool mover = true, bool shadow = true) {
    cv::Mat f = background.clone();
    if (mover) {
      const cv::Rect s = shadowBox(t) & cv::Rect(0, 0, f.cols, f.rows);
      if (shadow && s.area() > 0) {
        cv::Mat roi = f(s);
        roi.convertTo(roi, -1, 0.6, 0);
      }
      const cv::Rect m = moverBox(t) & cv::Rect(0, 0, f.cols, f.rows);
      if (m.area() > 0) f(m).setTo(cv::Scalar(30, 200, 240));
    }
    cv::Mat noise(f.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    cv::Mat out;
    f.convertTo(out, CV_16SC3);
    out += noise;
    out.convertTo(out, CV_8UC3);
    return out;
  }
};

MotionParams params(double scale) {
  MotionParams p;
  p.scale = scale;
  p.warmup = 20;
  return p;
}

void expectMoverBox(const std::vector<Blob>& blobs, int t, int tol) {
  ASSERT_EQ(blobs.size(), 1u) << "frame " << t;
  const cv::Rect truth = Scene::moverBox(t);
  const cv::Rect b = blobs[0].box;
  EXPECT_NEAR(b.x, truth.x, tol) << "frame " << t;
  EXPECT_NEAR(b.y, truth.y, tol) << "frame " << t;
  // The shadow to the right of the feet is not part of the object.
  EXPECT_LE(b.x + b.width, truth.x + truth.width + tol) << "frame " << t << ": the shadow joined the blob";
  EXPECT_NEAR(b.y + b.height, truth.y + truth.height, tol) << "frame " << t;
  EXPECT_NEAR(blobs[0].area, double(truth.area()), 0.15 * truth.area()) << "frame " << t;
  EXPECT_GT(blobs[0].fill, 0.85);
  EXPECT_NEAR(blobs[0].centroid.x, truth.x + 0.5 * truth.width, tol);
}

class MotionScale : public ::testing::TestWithParam<double> {};

TEST_P(MotionScale, MovingRectangleWithoutItsShadow) {
  Scene scene;
  MotionDetector det(params(GetParam()));
  size_t shadow_seen = 0;
  for (int t = 0; t < 60; ++t) {
    // The mover enters at frame 25, after the background settled.
    MotionResult r;
    const std::vector<Blob> blobs = det.detect(scene.frame(t - 25, t >= 25), &r);
    EXPECT_EQ(r.status, Status::kOk);
    EXPECT_EQ(r.frame, t);
    if (t < 20) {
      EXPECT_TRUE(r.warming_up);
      EXPECT_TRUE(blobs.empty());
    } else if (t < 25) {
      EXPECT_FALSE(r.warming_up);
      EXPECT_TRUE(blobs.empty()) << "frame " << t << ": a blob over a static scene";
    } else {
      expectMoverBox(blobs, t - 25, GetParam() < 1 ? 3 : 1);
      shadow_seen += r.shadow_pixels;
    }
  }
  EXPECT_EQ(det.frames(), 60);
  // MOG2 saw the shadow (and classed it shadow, not foreground).
  const double shadow_area = Scene::shadowBox(0).area() * GetParam() * GetParam();
  EXPECT_GT(double(shadow_seen) / 35.0, 0.7 * shadow_area);
  const cv::Mat& fg = det.foreground();
  ASSERT_EQ(fg.type(), CV_8UC1);
  EXPECT_EQ(fg.cols, int(std::lround(320 * GetParam())));
}

INSTANTIATE_TEST_SUITE_P(Scales, MotionScale, ::testing::Values(1.0, 0.5));

TEST(Motion, WithoutShadowDetectionTheShadowJoinsTheBlob) {
  // The counter-test: the same scene with MOG2's shadow detection off makes the box wider.
  Scene scene;
  MotionParams p = params(1.0);
  p.detect_shadows = false;
  MotionDetector det(p);
  std::vector<Blob> blobs;
  for (int t = 0; t < 40; ++t) blobs = det.detect(scene.frame(t - 25, t >= 25));
  ASSERT_FALSE(blobs.empty());
  const cv::Rect truth = Scene::moverBox(40 - 1 - 25);
  const auto widest = std::max_element(blobs.begin(), blobs.end(),
                                       [](const Blob& a, const Blob& b) { return a.box.width < b.box.width; });
  EXPECT_GT(widest->box.x + widest->box.width, truth.x + truth.width + 20);
}

TEST(Motion, WarmupReturnsNoBlobs) {
  Scene scene;
  MotionParams p = params(1.0);
  p.warmup = 8;
  MotionDetector det(p);
  for (int t = 0; t < 12; ++t) {
    MotionResult r;
    const std::vector<Blob> blobs = det.detect(scene.frame(t, t >= 5), &r);
    EXPECT_EQ(r.warming_up, t < 8) << t;
    if (t < 8) EXPECT_TRUE(blobs.empty()) << t;
    else EXPECT_EQ(blobs.size(), 1u) << t;  // the mover (entered at frame 5) is found at once
  }
  // warmup 0: the first moving frame after a static start already gives a blob.
  p.warmup = 0;
  MotionDetector det0(p);
  Scene s2;
  for (int t = 0; t < 5; ++t) EXPECT_TRUE(det0.detect(s2.frame(0, false)).empty());
  EXPECT_EQ(det0.detect(s2.frame(0, true, false)).size(), 1u);
}

TEST(Motion, SizeFilter) {
  Scene scene;
  MotionParams p = params(1.0);
  p.open_radius = 0;  // keep the small square
  MotionDetector det(p);
  for (int t = 0; t < 25; ++t) det.detect(scene.frame(0, false));
  cv::Mat f = scene.frame(0, true, false);
  f(cv::Rect(250, 30, 8, 8)).setTo(cv::Scalar(0, 0, 255));  // 64 px < min_area 150
  MotionResult r;
  std::vector<Blob> blobs = det.detect(f, &r);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].box, Scene::moverBox(0));
  EXPECT_EQ(r.rejected_small, 1u);
  EXPECT_EQ(r.components, 2u);
  // A thin slanted line (a swaying tape or wire): enough pixels, but a nearly empty box.
  f = scene.frame(0, false);
  cv::line(f, cv::Point(150, 20), cv::Point(300, 110), cv::Scalar(255, 255, 255), 2);
  blobs = det.detect(f, &r);
  EXPECT_TRUE(blobs.empty());
  EXPECT_EQ(r.rejected_thin, 1u);
  EXPECT_EQ(r.rejected_small, 0u);
  // A global light change (every pixel inverted) is one huge component: not an object.
  cv::Mat inv = 255 - scene.frame(1, false);
  blobs = det.detect(inv, &r);
  EXPECT_TRUE(blobs.empty());
  EXPECT_EQ(r.rejected_large, 1u);
}

TEST(Motion, MinAreaInFullResolutionUnits) {
  // At scale 0.5 a 14x14 square (196 full-resolution px) still passes min_area 150.
  Scene scene;
  MotionParams p = params(0.5);
  p.min_area = 150;
  MotionDetector det(p);
  for (int t = 0; t < 25; ++t) det.detect(scene.frame(0, false));
  cv::Mat f = scene.frame(0, false);
  f(cv::Rect(100, 40, 14, 14)).setTo(cv::Scalar(0, 0, 255));
  const std::vector<Blob> blobs = det.detect(f);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].area, 196, 40);
  EXPECT_NEAR(blobs[0].box.x, 100, 2);
  EXPECT_NEAR(blobs[0].box.width, 14, 3);
}

TEST(Motion, BackgroundImageAtFullResolution) {
  Scene scene;
  MotionDetector det(params(0.5));
  EXPECT_TRUE(det.backgroundImage().empty());
  for (int t = 0; t < 60; ++t) det.detect(scene.frame(t - 25, t >= 25));
  const cv::Mat bg = det.backgroundImage();
  ASSERT_EQ(bg.type(), CV_8UC3);
  ASSERT_EQ(bg.size(), scene.background.size());
  // Far from the mover's track the background is the static scene (blurred by the 0.5 scale).
  const cv::Rect top(0, 0, 320, 100);
  cv::Mat ref;
  cv::resize(scene.background, ref, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  cv::resize(ref, ref, scene.background.size(), 0, 0, cv::INTER_LINEAR);
  EXPECT_LT(cv::norm(bg(top), ref(top), cv::NORM_L1) / (top.area() * 3.0), 4.0);
  // The mover passed x 20 .. 260 at y 120 .. 180; the background there is the scene, not the mover.
  const cv::Rect path(30, 125, 60, 40);
  EXPECT_LT(cv::norm(bg(path), ref(path), cv::NORM_L1) / (path.area() * 3.0), 8.0);
}

TEST(Motion, BadInput) {
  Scene scene;
  MotionDetector det(params(0.5));
  EXPECT_THROW(det.detect(cv::Mat()), Error);
  cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(det.detect(grey), Error);
  cv::Mat f16(240, 320, CV_16UC3, cv::Scalar::all(0));
  EXPECT_THROW(det.detect(f16), Error);
  det.detect(scene.frame(0, false));
  cv::Mat small(120, 160, CV_8UC3, cv::Scalar::all(0));
  try {
    det.detect(small);
    FAIL() << "a size change was accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("frame 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("160x120"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_EQ(det.frames(), 1);  // the refused frames were not counted
  MotionParams p;
  p.scale = 0;
  EXPECT_THROW(MotionDetector{p}, Error);
  p = MotionParams{};
  p.shadow_threshold = 1.0;
  EXPECT_THROW(MotionDetector{p}, Error);
  p = MotionParams{};
  p.min_area = 0;
  EXPECT_THROW(MotionDetector{p}, Error);
  EXPECT_NO_THROW(MotionParams{}.validate());
}

// The real PETS 2009 S2.L1 view (768x576, 10 fps): people walking over the paved square.
TEST(MotionPets, PeopleAreDetectedAndTracked) {
  TERRAMAP_REQUIRE_SHARED(video, "pets2009_vtest/vtest.avi");
  cv::VideoCapture cap(video);
  ASSERT_TRUE(cap.isOpened()) << video;
  MotionDetector det;
  Tracker tracker;
  cv::Mat frame;
  size_t frames_with_blobs = 0, blobs_total = 0;
  std::vector<double> heights;
  int n = 0;
  for (; n < 300 && cap.read(frame); ++n) {
    const std::vector<Blob> blobs = det.detect(frame);
    tracker.update(n, blobs);
    frames_with_blobs += !blobs.empty();
    blobs_total += blobs.size();
    for (const Blob& b : blobs) heights.push_back(b.box.height);
  }
  ASSERT_EQ(n, 300);
  // Several people are on the square in every frame after the warm-up.
  EXPECT_GE(frames_with_blobs, size_t(300 - det.params().warmup - 5));
  EXPECT_GE(double(blobs_total) / (300 - det.params().warmup), 3.0);
  // Whole people, not heads or legs: the median blob is a standing person's height (~60-130 px).
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double median_h = heights[heights.size() / 2];
  EXPECT_GT(median_h, 50);
  EXPECT_LT(median_h, 160);
  // Long tracks (a walker crosses the view in 5 - 20 s), their feet on the paved square and paths,
  // never on the grass (the lower left and bottom of the view; nobody walks there in frames 0-299).
  // Grass in MOG2's background image is green: G exceeds R and B by more than 15.
  const cv::Mat bg = det.backgroundImage();
  ASSERT_EQ(bg.size(), frame.size());
  auto green = [&](cv::Point2f p) {
    const cv::Vec3b c = bg.at<cv::Vec3b>(std::clamp(int(p.y), 0, bg.rows - 1), std::clamp(int(p.x), 0, bg.cols - 1));
    return c[1] > c[2] + 15 && c[1] > c[0] + 15;
  };
  ASSERT_TRUE(green(cv::Point2f(100, 450)));   // the lawn, bottom left
  ASSERT_FALSE(green(cv::Point2f(500, 300)));  // the square
  size_t long_tracks = 0, points = 0, on_grass = 0;
  float lowest = 0;
  for (const TrackedObject& o : tracker.objects()) {
    if (o.observations < 30) continue;
    ++long_tracks;
    for (const cv::Point2f& p : o.path) {
      ++points;
      on_grass += green(p);
      lowest = std::max(lowest, p.y);
    }
  }
  EXPECT_GE(long_tracks, 8u);
  EXPECT_GE(points, 800u);
  EXPECT_LT(double(on_grass), 0.02 * double(points));
  EXPECT_LT(lowest, 0.8f * frame.rows);  // the bottom of the view is lawn
  // Most detections belong to long tracks (people are not split into parts and stay tracked).
  EXPECT_GT(double(points), 0.6 * double(blobs_total));
}

}  // namespace
