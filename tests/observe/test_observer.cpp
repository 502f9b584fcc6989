// The whole of terrain learned by watching (lib/observe/observer.hpp) on a synthetic street: tall
// vertically striped "people" walk along a sidewalk band, wide horizontally striped "vehicles"
// drive along a road band, an object classifier trained on such crops tells them apart; the
// learnt terrain must put sidewalk, road and background where they are. A scene where nothing
// moves gives "not enough paths observed" and no model.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/observe/observe_settings.hpp"
#include "terramap/observe/observer.hpp"
#include "settings_check.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

constexpr int kW = 320, kH = 240;
// Bands (rows): grass 0-79, sidewalk 80-129, road 130-199, grass 200-239.
constexpr int kSidewalkTop = 80, kRoadTop = 130, kRoadBottom = 200;

cv::Mat noisy(cv::Size s, cv::Scalar c, double sd, uint64_t seed) {
  cv::Mat m(s, CV_8UC3, c), n(s, CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0, sd);
  cv::Mat f;
  m.convertTo(f, CV_16SC3);
  f += n;
  f.convertTo(m, CV_8UC3);
  return m;
}

cv::Mat street() {
  cv::Mat img = noisy(cv::Size(kW, kH), cv::Scalar(40, 140, 50), 18, 1);  // grass (BGR)
  noisy(cv::Size(kW, kRoadTop - kSidewalkTop), cv::Scalar(170, 190, 200), 6, 2)
      .copyTo(img(cv::Rect(0, kSidewalkTop, kW, kRoadTop - kSidewalkTop)));
  noisy(cv::Size(kW, kRoadBottom - kRoadTop), cv::Scalar(70, 70, 72), 4, 3)
      .copyTo(img(cv::Rect(0, kRoadTop, kW, kRoadBottom - kRoadTop)));
  return img;
}

/// A striped object: vertical stripes (a "person") or horizontal ones (a "vehicle").
void drawObject(cv::Mat& img, cv::Rect r, bool vertical, int phase) {
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const int t = vertical ? (x - r.x) / 4 : (y - r.y) / 4;
      img.at<cv::Vec3b>(y, x) = ((t + phase) % 2) ? cv::Vec3b(20, 20, 230) : cv::Vec3b(240, 240, 240);
    }
}

cv::Mat street();

/// The object classifier of these scenes, trained on crops cut as the Observer cuts them (the
/// object's box grown by 10 % a side) from frames of the street with one object in it.
ObjectModel stripesModel() {
  ObjectFeatureParams fp;
  ObjectSamples s;
  s.dims = fp.dims();
  const cv::Mat scene = street();
  cv::RNG rng(5);
  for (int i = 0; i < 60; ++i) {
    const bool person = i % 2 == 0;
    const int x = rng.uniform(20, kW - 90);
    const cv::Rect r = person ? cv::Rect(x, 118 - 44, 18, 44) : cv::Rect(x, 185 - 26, 62, 26);
    cv::Mat f = scene.clone();
    drawObject(f, r, person, i % 3);
    const int mx = r.width / 10, my = r.height / 10;
    const cv::Mat crop = f(cv::Rect(r.x - mx, r.y - my, r.width + 2 * mx, r.height + 2 * my));
    const std::vector<float> feat = objectFeatures(crop, cv::Mat(), fp);
    s.X.insert(s.X.end(), feat.begin(), feat.end());
    s.y.push_back(person ? kObjectPerson : kObjectVehicle);
    s.group.push_back(i);
  }
  ObjectTrainParams tp;
  tp.C_grid = {10.0};
  tp.gamma_grid = {0.03};
  tp.folds = 3;
  ObjectModel m;
  const ObjectTrainResult r = trainObjectModel(s, fp, tp, m);
  EXPECT_EQ(r.status, Status::kOk) << r.message;
  return m;
}

ObserveParams smallParams() {
  ObserveParams p;
  p.motion.warmup = 5;
  p.path.min_observations = 20;
  p.data.sidewalk = p.data.road = 60;
  p.data.background = 120;
  p.data.candidates = 600;
  p.terrain.C_grid = {10.0};
  p.terrain.gamma_grid = {0.1};
  p.terrain.cv_folds = 3;
  return p;
}

TEST(Observer, LearnsSidewalkRoadAndBackgroundFromMovers) {
  const ObjectModel objects = stripesModel();
  ASSERT_TRUE(objects.trained());
  Observer obs(smallParams(), objects);
  const cv::Mat scene = street();
  // Two people walk right along the sidewalk (feet at y 118), two vehicles drive left along the
  // road (bottom at y 185), 4 px a frame.
  struct Mover {
    int start;
    bool person;
  };
  const Mover movers[] = {{10, true}, {14, false}, {45, true}, {50, false}};
  size_t classified = 0;
  for (int k = 0; k < 150; ++k) {
    cv::Mat f = scene.clone();
    for (const Mover& m : movers) {
      const int t = k - m.start;
      if (t < 0) continue;
      const cv::Rect r = m.person ? cv::Rect(-20 + 4 * t, 118 - 44, 18, 44) : cv::Rect(kW - 4 * t, 185 - 26, 62, 26);
      drawObject(f, r, m.person, t / 2);
    }
    classified += obs.feed(f).classified;
  }
  EXPECT_GT(classified, 100u);
  TerrainModel model;
  cv::Mat terrain;
  const ObserveResult r = obs.finish(model, terrain);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.frames, 150u);
  EXPECT_EQ(r.paths.humans, 2u);
  EXPECT_EQ(r.paths.vehicles, 2u);
  EXPECT_FALSE(r.two_class);
  ASSERT_TRUE(model.trained());
  EXPECT_EQ(model.classes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(r.data.patches[1], 60u);
  EXPECT_EQ(r.data.patches[2], 60u);
  EXPECT_GT(r.data.patches[0], 30u);
  ASSERT_EQ(terrain.size(), scene.size());
  ASSERT_EQ(terrain.type(), CV_8UC1);
  // Band interiors (6 px from each edge) against the truth.
  size_t right = 0, all = 0;
  for (int y = 0; y < kH; ++y) {
    const bool edge = std::abs(y - kSidewalkTop) < 8 || std::abs(y - kRoadTop) < 8 || std::abs(y - kRoadBottom) < 8;
    if (edge) continue;
    const uint8_t truth = y >= kSidewalkTop && y < kRoadTop ? 1 : y >= kRoadTop && y < kRoadBottom ? 2 : 0;
    for (int x = 8; x < kW - 8; ++x, ++all) right += terrain.at<uint8_t>(y, x) == truth;
  }
  EXPECT_GT(double(right) / double(all), 0.9);
  // The background image is the scene without its movers.
  cv::Mat diff;
  cv::absdiff(obs.background(), scene, diff);
  EXPECT_LT(cv::mean(diff)[0], 10.0);
}

TEST(Observer, NothingMovesIsNotEnoughPaths) {
  const ObjectModel objects = stripesModel();
  Observer obs(smallParams(), objects);
  const cv::Mat scene = street();
  for (int k = 0; k < 40; ++k) obs.feed(scene);
  TerrainModel model;
  cv::Mat terrain(4, 4, CV_8UC1);
  const ObserveResult r = obs.finish(model, terrain);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("not enough paths observed"), std::string::npos) << r.message;
  EXPECT_FALSE(model.trained());
  EXPECT_TRUE(terrain.empty());
}

TEST(ObserveParams, EachPartHasItsOwnTableThatItsValidateReads) {
  testing::expectBoundToTheirFields(motionSettings(), motionSettingInfo(), MotionParams{});
  testing::expectBoundToTheirFields(trackerSettings(), trackerSettingInfo(), TrackerParams{});
  testing::expectBoundToTheirFields(pathSettings(), pathSettingInfo(), PathParams{});
  testing::expectBoundToTheirFields(terrainDataSettings(), terrainDataSettingInfo(), TerrainDataParams{});
  // observe's flags are the parts' own descriptions, not copies that could drift.
  for (const SettingInfo& i : observeSettingInfo())
    for (const auto* part : {&motionSettingInfo(), &trackerSettingInfo(), &pathSettingInfo(), &terrainDataSettingInfo()})
      for (const SettingInfo& s : *part) {
        if (s.key == i.key && i.key != "seed") {
          EXPECT_EQ(s.describe(), i.describe()) << i.key;
        }
      }
}

TEST(ObserveParams, SettingsTableHasTheStructsDefaultsAndReachesEachField) {
  // `seed` sets two fields (the patch sampling's and the folds'): checked apart.
  Settings<ObserveParams> table = observeSettings();
  const Setting<ObserveParams> seed = *findSetting(table, "seed");
  std::vector<SettingInfo> described = observeSettingInfo();
  table.pop_back();
  described.pop_back();
  ASSERT_EQ(seed.key, "seed");
  testing::expectBoundToTheirFields(table, described, ObserveParams{});
  ObserveParams p;
  EXPECT_EQ(parseSettingFlag(seed, seed.default_text), seed.get(p));
  seed.set(p, parseSettingFlag(seed, "7"));
  EXPECT_EQ(p.data.seed, 7u);
  EXPECT_EQ(p.terrain.seed, 7u);
  EXPECT_NE(testing::errorOf([&] { parseSettingFlag(seed, "-1"); }), "");
  // Every described value is one validate() accepts, at its default.
  EXPECT_NO_THROW(ObserveParams{}.validate());
}

TEST(Observer, BadInput) {
  const ObjectModel objects = stripesModel();
  EXPECT_THROW(Observer(smallParams(), ObjectModel()), Error);
  ObserveParams bad = smallParams();
  bad.crop_margin = -1;
  EXPECT_THROW(Observer(bad, objects), Error);
  Observer obs(smallParams(), objects);
  EXPECT_THROW(obs.feed(cv::Mat()), Error);
  obs.feed(street());
  EXPECT_THROW(obs.feed(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0))), Error);
  TerrainModel model;
  cv::Mat terrain;
  Observer none(smallParams(), objects);
  EXPECT_EQ(none.finish(model, terrain).status, Status::kFailed);
}

}  // namespace
}  // namespace terramap

