// The terrain classifier of Yi, Song & Cho 2014 §3.4 - 3.5: eq. (8) features on synthetic
// patches, the integral-image path against the direct one, patch sampling, the 3-class and the
// 2-class SVM on a synthetic three-texture scene, the model file round trip, params checks.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/terrain_settings.hpp"
#include "settings_check.hpp"

namespace terramap {
namespace {

/// 192x144: background (green, vertical stripes) on top and on the left, sidewalk (light grey,
/// horizontal lines) in the middle band, road (dark, smooth) at the bottom. `classes` restricts
/// the scene to those classes (the others' pixels become background).
cv::Mat makeScene(unsigned seed, cv::Mat& truth, bool with_sidewalk = true) {
  const int W = 192, H = 144;
  cv::Mat img(H, W, CV_8UC3);
  truth.create(H, W, CV_8UC1);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 6.f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      uint8_t cls = (y < 48 || x < 32) ? 0 : (y < 90 ? 1 : 2);
      if (!with_sidewalk && cls == 1) cls = 0;
      float b, g, r;
      if (cls == 0) {
        const float s = (x / 2) % 2 ? 35.f : -35.f;
        b = 50 + s; g = 140 + s; r = 60 + s;
      } else if (cls == 1) {
        const float s = (y % 4 == 0) ? -60.f : 0.f;
        b = g = r = 175 + s;
      } else {
        b = 80; g = 72; r = 70;
      }
      const float n = noise(rng);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(b + n), cv::saturate_cast<uint8_t>(g + n),
                                          cv::saturate_cast<uint8_t>(r + n));
      truth.at<uint8_t>(y, x) = cls;
    }
  return img;
}

double accuracy(const cv::Mat& labels, const cv::Mat& truth) {
  return double(cv::countNonZero(labels == truth)) / double(truth.total());
}

/// Accuracy on the pixels farther than a patch from any class border (patches there straddle
/// two textures, so the border band is where a patch classifier errs).
double interiorAccuracy(const cv::Mat& labels, const cv::Mat& truth) {
  cv::Mat lo, hi;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25));
  cv::erode(truth, lo, k);
  cv::dilate(truth, hi, k);
  const cv::Mat interior = lo == hi;
  return double(cv::countNonZero((labels == truth) & interior)) / double(cv::countNonZero(interior));
}

TEST(TerrainClassifierParams, SettingsTableHasTheStructsDefaultsAndReachesEachField) {
  testing::expectBoundToTheirFields(terrainClassifierSettings(), terrainClassifierSettingInfo(), TerrainClassifierParams{});
}

TEST(TerrainFeatures, UniformPatchGivesItsColourAndNoEdges) {
  const cv::Mat patch(12, 12, CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  const auto f = terrainPatchFeatures(patch, 24.0);
  EXPECT_NEAR(f[0], 30 / 255.0, 1e-6);  // r
  EXPECT_NEAR(f[1], 20 / 255.0, 1e-6);  // g
  EXPECT_NEAR(f[2], 10 / 255.0, 1e-6);  // b
  cv::Mat lab;
  cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar(10, 20, 30)), lab, cv::COLOR_BGR2Lab);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[size_t(3 + k)], lab.at<cv::Vec3b>(0, 0)[k] / 255.0, 1e-6);
  for (int k = 6; k < 10; ++k) EXPECT_EQ(f[size_t(k)], 0.f);
  EXPECT_EQ(f[10], 1.f);  // every block is a non-edge
}

TEST(TerrainFeatures, StripesFillTheirOrientationBin) {
  cv::Mat vert(12, 12, CV_8UC3), horiz(12, 12, CV_8UC3);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) {
      vert.at<cv::Vec3b>(y, x) = (x / 2) % 2 ? cv::Vec3b(200, 200, 200) : cv::Vec3b(20, 20, 20);
      horiz.at<cv::Vec3b>(y, x) = (y / 2) % 2 ? cv::Vec3b(200, 200, 200) : cv::Vec3b(20, 20, 20);
    }
  const auto v = terrainPatchFeatures(vert, 24.0), h = terrainPatchFeatures(horiz, 24.0);
  // Columns of width 2: every other block straddles a vertical edge (6 of the 11 block columns
  // x = 1, 3, ..., 9 are edges: 5 / 11), the rest is flat.
  EXPECT_NEAR(v[6], 5.0 / 11.0, 1e-6);
  EXPECT_EQ(v[7], 0.f);
  EXPECT_EQ(v[8], 0.f);
  EXPECT_EQ(v[9], 0.f);
  EXPECT_NEAR(v[6] + v[10], 1.0, 1e-6);
  EXPECT_NEAR(h[7], 5.0 / 11.0, 1e-6);
  EXPECT_EQ(h[6], 0.f);
  // A diagonal step: the 45 / 135 bins.
  cv::Mat diag(12, 12, CV_8UC3);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) diag.at<cv::Vec3b>(y, x) = x + y < 12 ? cv::Vec3b(20, 20, 20) : cv::Vec3b(220, 220, 220);
  const auto d = terrainPatchFeatures(diag, 24.0);
  // The step runs from bottom left to top right (a 45 degree edge): blocks across it differ
  // between their top-left and bottom-right pixels, the 45 degree filter's pair.
  EXPECT_GT(d[8], 0.f);
  EXPECT_EQ(d[9], 0.f);
  EXPECT_EQ(d[6], 0.f);
}

TEST(TerrainFeatures, IntegralImagesEqualTheDirectFeatures) {
  cv::Mat img(60, 80, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(256));
  TerrainFeatureImage fi;
  fi.compute(img, 24.0);
  for (int y : {0, 7, 48})
    for (int x : {0, 13, 68}) {
      const auto ref = terrainPatchFeatures(img(cv::Rect(x, y, 12, 12)), 24.0);
      float f[kTerrainFeatureDims];
      fi.features(x, y, 12, f);
      for (int k = 0; k < kTerrainFeatureDims; ++k) EXPECT_NEAR(f[k], ref[size_t(k)], 1e-5) << x << "," << y << " " << k;
    }
  EXPECT_THROW(fi.compute(cv::Mat(), 24.0), Error);
  EXPECT_THROW(fi.compute(cv::Mat(10, 10, CV_8UC1), 24.0), Error);
}

TEST(TerrainSampling, PatchesLieInsideTheirClassAndRepeatWithTheSeed) {
  cv::Mat truth;
  makeScene(1, truth);
  TerrainSamplingParams sp;
  sp.per_class = {40, 20, 20};
  TerrainSamplingResult r;
  const auto a = sampleTerrainPatches(truth, sp, &r);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(a.size(), 80u);
  EXPECT_EQ(r.sampled[0], 40u);
  EXPECT_GT(r.candidates[1], 20u);
  std::set<std::tuple<int, int, int>> distinct;
  for (const auto& p : a) {
    const cv::Mat roi = truth(cv::Rect(p.x, p.y, 12, 12));
    EXPECT_EQ(cv::countNonZero(roi != p.cls), 0) << p.x << "," << p.y;
    distinct.insert({p.x, p.y, p.cls});
  }
  EXPECT_EQ(distinct.size(), a.size());
  const auto b = sampleTerrainPatches(truth, sp);
  ASSERT_EQ(b.size(), a.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k].x == b[k].x && a[k].y == b[k].y && a[k].cls == b[k].cls);
  sp.seed = 2;
  const auto c = sampleTerrainPatches(truth, sp);
  bool differ = false;
  for (size_t k = 0; k < a.size(); ++k) differ |= a[k].x != c[k].x || a[k].y != c[k].y;
  EXPECT_TRUE(differ);
  // Fewer candidates than asked: all of them; a truth of thin stripes: none.
  cv::Mat stripes(40, 40, CV_8UC1);
  for (int y = 0; y < 40; ++y) stripes.row(y).setTo(y % 3);
  TerrainSamplingResult rs;
  EXPECT_TRUE(sampleTerrainPatches(stripes, sp, &rs).empty());
  EXPECT_EQ(rs.candidates[0] + rs.candidates[1] + rs.candidates[2], 0u);
  cv::Mat small(14, 14, CV_8UC1, cv::Scalar(1));
  EXPECT_EQ(sampleTerrainPatches(small, sp).size(), 9u);  // 3 x 3 positions
  EXPECT_THROW(sampleTerrainPatches(cv::Mat(10, 10, CV_8UC3), sp), Error);
}

struct Trained {
  TerrainModel model;
  TerrainTrainResult result;
};

Trained trainOn(unsigned seed, bool with_sidewalk = true) {
  cv::Mat truth;
  const cv::Mat img = makeScene(seed, truth, with_sidewalk);
  TerrainSamplingParams sp;
  sp.per_class = {100, 50, 50};
  Trained t;
  TerrainClassifierParams p;
  t.result = trainTerrainModel(img, sampleTerrainPatches(truth, sp), p, t.model);
  return t;
}

TEST(TerrainClassifier, ThreeTexturesAreClassifiedOnAnotherNoiseDraw) {
  const Trained t = trainOn(1);
  ASSERT_EQ(t.result.status, Status::kOk) << t.result.message;
  EXPECT_FALSE(t.result.two_class);
  EXPECT_EQ(t.model.classes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(t.model.pairs.size(), 3u);
  EXPECT_EQ(t.result.cv.size(), 12u);
  EXPECT_GT(t.result.cv_accuracy, 0.97);
  EXPECT_GT(t.result.support_vectors, 0u);
  cv::Mat truth, labels;
  const cv::Mat img = makeScene(7, truth);
  TerrainClassifier tc(t.model);
  const TerrainResult r = tc.classify(img, labels);
  EXPECT_EQ(r.status, Status::kOk);
  ASSERT_EQ(labels.size(), img.size());
  ASSERT_EQ(labels.type(), CV_8UC1);
  EXPECT_EQ(r.pixels, img.total());
  EXPECT_EQ(r.counts[0] + r.counts[1] + r.counts[2], img.total());
  EXPECT_GT(r.counts[1], 0u);
  EXPECT_GT(accuracy(labels, truth), 0.88);
  EXPECT_GT(interiorAccuracy(labels, truth), 0.99);
  // Nearest fill and stride 3 too.
  tc.setFill(TerrainFill::kNearest);
  tc.setStride(3);
  tc.classify(img, labels);
  EXPECT_GT(accuracy(labels, truth), 0.88);
  EXPECT_GT(interiorAccuracy(labels, truth), 0.99);
  EXPECT_THROW(tc.setStride(13), Error);
  EXPECT_THROW(tc.classify(cv::Mat(8, 8, CV_8UC3), labels), Error);
  // The model's own per-row prediction agrees with the dense path on patch centres.
  TerrainFeatureImage fi;
  fi.compute(img, t.model.edge_threshold);
  float f[kTerrainFeatureDims];
  fi.features(100, 110, 12, f);
  EXPECT_EQ(t.model.predict(f), 2);
  fi.features(100, 60, 12, f);
  EXPECT_EQ(t.model.predict(f), 1);
  fi.features(100, 10, 12, f);
  EXPECT_EQ(t.model.predict(f), 0);
}

TEST(TerrainClassifier, TwoClassesGiveATwoClassModel) {
  const Trained t = trainOn(3, /*with_sidewalk=*/false);
  ASSERT_EQ(t.result.status, Status::kOk) << t.result.message;
  EXPECT_TRUE(t.result.two_class);
  EXPECT_TRUE(t.model.twoClass());
  EXPECT_EQ(t.model.classes, (std::vector<int>{0, 2}));
  ASSERT_EQ(t.model.pairs.size(), 1u);
  EXPECT_EQ(t.result.patches[1], 0u);
  cv::Mat truth, labels;
  const cv::Mat img = makeScene(8, truth, false);
  const TerrainResult r = TerrainClassifier(t.model).classify(img, labels);
  EXPECT_EQ(r.counts[1], 0u);
  EXPECT_GT(accuracy(labels, truth), 0.9);
  EXPECT_GT(interiorAccuracy(labels, truth), 0.99);
  // Round trip of the 2-class model.
  EXPECT_EQ(TerrainModel::deserialize(t.model.serialize()).serialize(), t.model.serialize());
}

TEST(TerrainClassifier, OneClassFails) {
  cv::Mat truth;
  const cv::Mat img = makeScene(1, truth);
  std::vector<TerrainPatch> px{{0, 0, 0}, {10, 0, 0}, {20, 0, 0}, {30, 0, 0}, {40, 0, 0}, {50, 100, 2}};
  TerrainModel m;
  const TerrainTrainResult r = trainTerrainModel(img, px, TerrainClassifierParams{}, m);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("two classes"), std::string::npos) << r.message;
  EXPECT_FALSE(m.trained());
  std::vector<TerrainPatch> out{{185, 0, 0}};
  EXPECT_THROW(trainTerrainModel(img, out, TerrainClassifierParams{}, m), Error);
  std::vector<TerrainPatch> bad{{0, 0, 3}};
  EXPECT_THROW(trainTerrainModel(img, bad, TerrainClassifierParams{}, m), Error);
}

TEST(TerrainModelFile, RoundTripGivesIdenticalPredictions) {
  const Trained t = trainOn(2);
  ASSERT_EQ(t.result.status, Status::kOk);
  const std::string text = t.model.serialize();
  const TerrainModel back = TerrainModel::deserialize(text);
  EXPECT_EQ(back.serialize(), text);
  EXPECT_EQ(back.classes, t.model.classes);
  EXPECT_EQ(back.patch, 12);
  cv::Mat truth, a, b;
  const cv::Mat img = makeScene(9, truth);
  TerrainClassifier(t.model).classify(img, a);
  TerrainClassifier(back).classify(img, b);
  EXPECT_EQ(cv::countNonZero(a != b), 0);

  EXPECT_THROW(TerrainModel::deserialize(text.substr(0, text.size() - 3)), Error);  // truncated
  EXPECT_THROW(TerrainModel::deserialize("terramap-visual-model 1\n"), Error);
  EXPECT_THROW(TerrainModel::deserialize("terramap-terrain-model 2\n"), Error);
  std::string no_pairs = text.substr(0, text.find("pair "));
  EXPECT_THROW(TerrainModel::deserialize(no_pairs), Error);
  std::string bad_patch = text;
  bad_patch.replace(bad_patch.find("patch 12"), 8, "patch 0x");
  EXPECT_THROW(TerrainModel::deserialize(bad_patch), Error);
  std::string dup = text;
  dup.insert(dup.find("stride"), "stride 6\n");
  EXPECT_THROW(TerrainModel::deserialize(dup), Error);
  try {
    TerrainModel::deserialize(bad_patch);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("terrain model"), std::string::npos) << e.what();
  }
}

// SvmParams' class weights (added for §3.5's weights by count): weighing one class up moves the
// boundary of two overlapping classes into the other.
TEST(TerrainClassWeights, WeighingAClassUpWidensItsSide) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.f, 1.f);
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int k = 0; k < 200; ++k) {
    X.push_back(n(rng) - 0.7f);
    y.push_back(-1);
    X.push_back(n(rng) + 0.7f);
    y.push_back(1);
  }
  auto positives = [&](double wp, double wn) {
    SvmParams p;
    p.kernel = SvmParams::Kernel::kRbf;
    p.C = 1;
    p.gamma = 0.5;
    p.weight_positive = wp;
    p.weight_negative = wn;
    SvmModel m;
    m.train(X, y, 1, p);
    int pos = 0;
    for (float v = -3.f; v <= 3.f; v += 0.01f) pos += m.decision(&v) > 0;
    return pos;
  };
  const int even = positives(1, 1), up = positives(8, 1), down = positives(1, 8);
  EXPECT_GT(up, even + 20);
  EXPECT_LT(down, even - 20);
  SvmParams bad;
  bad.weight_negative = 0;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(TerrainParams, Validate) {
  TerrainClassifierParams p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_EQ(p.patch, 12);
  auto bad = [](auto f) {
    TerrainClassifierParams q;
    f(q);
    EXPECT_THROW(q.validate(), Error);
  };
  bad([](TerrainClassifierParams& q) { q.patch = 3; });
  bad([](TerrainClassifierParams& q) { q.patch = 65; });
  bad([](TerrainClassifierParams& q) { q.stride = 0; });
  bad([](TerrainClassifierParams& q) { q.stride = 13; });
  bad([](TerrainClassifierParams& q) { q.edge_threshold = 0; });
  bad([](TerrainClassifierParams& q) { q.C_grid.clear(); });
  bad([](TerrainClassifierParams& q) { q.gamma_grid = {0.1, -1}; });
  bad([](TerrainClassifierParams& q) { q.cv_folds = 1; });
  bad([](TerrainClassifierParams& q) { q.cv_tolerance = 0.5; });
  bad([](TerrainClassifierParams& q) { q.min_class_patches = 1; });
  TerrainSamplingParams s;
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.per_class[0], 400u);
  s.patch = 2;
  EXPECT_THROW(s.validate(), Error);
  EXPECT_THROW(TerrainClassifier(TerrainModel{}), Error);
}

}  // namespace
}  // namespace terramap
