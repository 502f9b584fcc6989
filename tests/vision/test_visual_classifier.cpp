// Tests of the visual classifier (Algorithm 1 + RBF SVM), its model file, dense prediction
// (table vs exact vs libsvm) and the §7.1.1 mask refinement, on synthetic images.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "terramap/vision/visual_classifier.hpp"
#include "terramap/vision/visual_roc.hpp"
#include "settings_check.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

/// 160 x 120: rows >= 60 smooth green "ground" (slight noise), rows < 60 a coarse grey/brown
/// speckle "non-ground" (strong texture).
cv::Mat twoRegionImage(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, 1.f);
  cv::Mat img(120, 160, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      if (y >= 60) {
        p = cv::Vec3b(cv::saturate_cast<uchar>(40 + 6 * n(rng)), cv::saturate_cast<uchar>(150 + 8 * n(rng)),
                      cv::saturate_cast<uchar>(60 + 6 * n(rng)));
      } else {
        const bool dark = ((x / 2) + (y / 2) * 7 + int(3 * n(rng))) % 3 == 0;
        const float g = dark ? 60.f : 170.f;
        p = cv::Vec3b(cv::saturate_cast<uchar>(g - 20 + 10 * n(rng)), cv::saturate_cast<uchar>(g + 10 * n(rng)),
                      cv::saturate_cast<uchar>(g + 15 + 10 * n(rng)));
      }
    }
  return img;
}

std::vector<TrainingPixel> samplePixels(size_t per_class, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 159), top(0, 55), bottom(64, 119);
  std::vector<TrainingPixel> px;
  for (size_t k = 0; k < per_class; ++k) {
    px.push_back({u(rng), bottom(rng), 1, 5.f, int32_t(px.size())});
    px.push_back({u(rng), top(rng), -1, 9.f, int32_t(px.size())});
  }
  return px;
}

double maskAccuracy(const cv::Mat& mask) {
  size_t ok = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) ok += (mask.at<uint8_t>(y, x) == 255) == (y >= 60);
  return double(ok) / double(mask.total());
}

struct Trained {
  VisualModel model;
  VisualTrainResult result;
};

const Trained& trained() {
  static const Trained t = [] {
    Trained r;
    VisualTrainParams p;
    r.result = trainVisualModel(twoRegionImage(1), samplePixels(200, 2), p, r.model);
    return r;
  }();
  return t;
}

TEST(VisualClassifier, TrainsSelectsAndClassifies) {
  const Trained& t = trained();
  ASSERT_EQ(t.result.status, Status::kOk) << t.result.message;
  EXPECT_EQ(t.result.ground_pixels, 200u);
  EXPECT_EQ(t.result.non_ground_pixels, 200u);
  ASSERT_EQ(t.model.selected.size(), 5u);
  EXPECT_EQ(std::set<int>(t.model.selected.begin(), t.model.selected.end()).size(), 5u);
  EXPECT_EQ(t.result.selection.selected, t.model.selected);
  EXPECT_EQ(t.result.cv.size(), 9u);
  EXPECT_GT(t.result.cv_accuracy, 0.9);
  EXPECT_GT(t.result.support_vectors, 0u);
  EXPECT_EQ(t.model.svm.dims(), 5);
  // Held-out image of the same kind.
  DenseClassifier dense(t.model);
  cv::Mat mask;
  const DenseResult r = dense.classify(twoRegionImage(3), mask);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.pixels, 160u * 120u);
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_GT(maskAccuracy(mask), 0.9);
}

TEST(VisualClassifier, TextureCandidatesOnlyWhenAsked) {
  // Ground and non-ground of the same mean grey: smooth paint (rows < 60) against a grainy
  // surface (rows >= 60, +-40 grey levels). The colours cannot tell them apart; the local standard
  // deviation can.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> grain(-40, 40);
  cv::Mat img(120, 160, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int g = y >= 60 ? 120 + grain(rng) : 120;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(g), uchar(g), uchar(g));
    }
  const std::vector<TrainingPixel> px = samplePixels(200, 6);
  VisualTrainParams p;  // the paper's 15 candidates
  VisualModel m;
  ASSERT_EQ(trainVisualModel(img, px, p, m).status, Status::kOk);
  for (int f : m.selected) EXPECT_LT(f, terramap::kNumPaperVisualFeatures) << f;
  p.texture = true;
  p.selection.select = 1;
  const VisualTrainResult r = trainVisualModel(img, px, p, m);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_EQ(m.selected.size(), 1u);
  EXPECT_GE(m.selected[0], terramap::kFeatStd0) << terramap::visualFeatureNames()[size_t(m.selected[0])];
  EXPECT_GT(r.cv_accuracy, 0.95);
  // select is bounded by the pool.
  p.selection.select = 16;
  EXPECT_NO_THROW(p.validate());
  p.texture = false;
  EXPECT_THROW(p.validate(), Error);
}

TEST(VisualClassifier, GivenFeaturesAndTooFewPixels) {
  VisualTrainParams p;
  VisualModel m;
  const VisualTrainResult r = trainVisualModelOn(twoRegionImage(1), samplePixels(100, 4), p, {0, 1, 2}, m);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(m.selected, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(r.selection.selected.empty());
  EXPECT_THROW(trainVisualModelOn(twoRegionImage(1), samplePixels(100, 4), p, {0, 0}, m), Error);
  EXPECT_THROW(trainVisualModelOn(twoRegionImage(1), samplePixels(100, 4), p, {18}, m), Error);
  // A texture feature may be given even when the texture candidates are off (the pool is for
  // the selection only).
  ASSERT_EQ(trainVisualModelOn(twoRegionImage(1), samplePixels(100, 4), p, {terramap::kFeatStd1, 0}, m).status, Status::kOk);
  EXPECT_EQ(m.selected, (std::vector<int>{terramap::kFeatStd1, 0}));

  std::vector<TrainingPixel> px = samplePixels(100, 4);
  std::vector<TrainingPixel> mostly_ground;
  size_t neg = 0;
  for (const auto& q : px)
    if (q.label > 0 || neg < 10) {
      mostly_ground.push_back(q);
      neg += q.label < 0;
    }
  ASSERT_LT(neg, p.min_class_pixels);
  const VisualTrainResult few = trainVisualModel(twoRegionImage(1), mostly_ground, p, m);
  EXPECT_EQ(few.status, Status::kFailed);
  EXPECT_NE(few.message.find("too few training pixels"), std::string::npos) << few.message;
  EXPECT_THROW(trainVisualModel(cv::Mat(10, 10, CV_8UC1), px, p, m), Error);
  px[0].u = 500;
  EXPECT_THROW(trainVisualModel(twoRegionImage(1), px, p, m), Error);
}

TEST(FeatureSetRoc, SelectedAllAndRemainingOnARegularSample) {
  // Fig. 14 on the two-region image: truth ground below row 60, the top 10 rows left out.
  const cv::Mat img = twoRegionImage(1);
  cv::Mat truth(img.size(), CV_8UC1, cv::Scalar(0));
  truth.rowRange(60, 120).setTo(1);
  truth.rowRange(0, 10).setTo(2);
  FeatureSetRocParams p;
  p.roc_pixels = 1000;
  const FeatureSetRocResult r = compareFeatureSets(img, samplePixels(200, 2), trained().model, truth, p);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.sampled, size_t(110 * 160 / (110 * 160 / 1000)) + 1);  // every 17th of 17600 pixels, from the first
  ASSERT_EQ(r.sets.size(), 3u);
  EXPECT_EQ(r.sets[0].name, "selected");
  EXPECT_EQ(r.sets[0].features, trained().model.selected);
  EXPECT_EQ(r.sets[1].features.size(), size_t(kNumVisualFeatures));
  EXPECT_EQ(r.sets[2].features.size(), size_t(kNumVisualFeatures) - trained().model.selected.size());
  for (const FeatureSetRoc& s : r.sets) {
    EXPECT_EQ(s.curve.positives + s.curve.negatives, r.sampled) << s.name;
    // Evaluated pixels 0..17599 in row order, ground from 8000 (row 60) on: every 17th is sampled.
    EXPECT_EQ(s.curve.positives, size_t(17599 / 17 - 7999 / 17)) << s.name;
    EXPECT_GT(s.support_vectors, 0u) << s.name;
  }
  EXPECT_GT(r.sets[0].curve.auc, 0.98);  // an easy image: the selected features separate it
  EXPECT_GT(r.sets[0].accuracy, 0.95);
  // Settings and inputs of the wrong kind.
  p.roc_pixels = 50;
  EXPECT_THROW(compareFeatureSets(img, samplePixels(200, 2), trained().model, truth, p), Error);
  EXPECT_THROW(compareFeatureSets(img, samplePixels(200, 2), trained().model, truth.rowRange(0, 60)), Error);
}

TEST(VisualModelFile, RoundTripAndRejects) {
  const Trained& t = trained();
  const std::string text = t.model.serialize();
  const VisualModel back = VisualModel::deserialize(text);
  EXPECT_EQ(back.selected, t.model.selected);
  EXPECT_EQ(back.features.haar_sizes, t.model.features.haar_sizes);
  EXPECT_EQ(back.features.smoothing, t.model.features.smoothing);
  const float row[5] = {0.2f, 0.5f, 0.3f, 0.01f, -0.02f};
  EXPECT_NEAR(back.svm.decision(row), t.model.svm.decision(row), 1e-9);
  EXPECT_THROW(VisualModel::deserialize("terramap-ground-model 1\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 2\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 1\nfeatures R G\nbogus 1\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 1\nfeatures R R\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 1\nfeatures R nope\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 1\nsmoothing 4\n"), Error);
  EXPECT_THROW(VisualModel::deserialize("terramap-visual-model 1\nfeatures R G\n"), Error);  // no svm
  // SVM of 5 dims under a 2-feature line.
  std::string wrong = text;
  const size_t at = wrong.find("\nfeatures ") + 1;
  wrong.replace(at, wrong.find('\n', at) - at, "features R G");
  EXPECT_THROW(VisualModel::deserialize(wrong), Error);
  // Truncated support vectors.
  EXPECT_THROW(VisualModel::deserialize(text.substr(0, text.size() - 40)), Error);
}

TEST(DenseClassifier, TableOfEveryWidthMatchesTheExactDecision) {
  // The table is one matrix product over the first D / 2 dimensions (rows) and the others
  // (columns): for models of 1 to 6 features its values at the support vectors and near them
  // (the measured interpolation error) stay those of the exact decision function.
  const cv::Mat img = twoRegionImage(1);
  const std::vector<TrainingPixel> px = samplePixels(150, 3);
  const std::vector<int> all = {kFeatR, kFeatG, kFeatB, kFeatH, kFeatS, kFeatV};
  for (size_t d = 1; d <= all.size(); ++d) {
    VisualModel m;
    VisualTrainParams p;
    const VisualTrainResult r = trainVisualModelOn(img, px, p, std::vector<int>(all.begin(), all.begin() + long(d)), m);
    ASSERT_EQ(r.status, Status::kOk) << d;
    DenseClassifier fast(m);
    ASSERT_GT(fast.tableEntries(), 0u) << d;
    EXPECT_LT(fast.maxTableError(), 0.25) << d << " features";
  }
}

TEST(DenseClassifier, TableAgreesWithExactAndLibsvm) {
  const Trained& t = trained();
  const cv::Mat img = twoRegionImage(5);
  DenseClassifierParams ep;
  ep.mode = DenseClassifierParams::Mode::kExact;
  DenseClassifier exact(t.model, ep), fast(t.model);
  EXPECT_GT(fast.tableEntries(), 0u);
  EXPECT_EQ(fast.cellsPerDim(), 12);
  cv::Mat me, mf, de, df;
  const DenseResult re = exact.classify(img, me, &de);
  const DenseResult rf = fast.classify(img, mf, &df);
  EXPECT_EQ(re.exact_pixels, img.total());
  EXPECT_EQ(rf.exact_pixels, 0u);
  EXPECT_GE(double(cv::countNonZero(me == mf)) / double(img.total()), 0.97);
  // Exact decisions are libsvm's.
  std::vector<cv::Mat> maps;
  computeVisualFeatures(img, t.model.features, maps);
  std::vector<float> rows;
  std::vector<cv::Point> at;
  for (int y = 0; y < img.rows; y += 13)
    for (int x = 0; x < img.cols; x += 17) {
      at.push_back({x, y});
      for (int f : t.model.selected) rows.push_back(maps[size_t(f)].at<float>(y, x));
    }
  std::vector<double> lib(at.size());
  t.model.svm.decisionsLibsvm(rows.data(), at.size(), lib.data());
  for (size_t k = 0; k < at.size(); ++k) EXPECT_NEAR(de.at<float>(at[k]), lib[k], 1e-4 * std::max(1.0, std::abs(lib[k])));
  // Re-evaluating every pixel through the float path (huge margin) matches the exact values.
  DenseClassifierParams all;
  all.margin_scale = 1e9;
  all.outside_exact = true;
  DenseClassifier band(t.model, all);
  cv::Mat mb, db;
  const DenseResult rb = band.classify(img, mb, &db);
  EXPECT_EQ(rb.exact_pixels, img.total());
  double worst = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      worst = std::max(worst, double(std::abs(db.at<float>(y, x) - de.at<float>(y, x))));
  EXPECT_LT(worst, 1e-3);
  // Buffers reused, same result on a second call.
  cv::Mat mf2;
  fast.classify(img, mf2);
  EXPECT_EQ(cv::countNonZero(mf2 != mf), 0);
  EXPECT_THROW(fast.classify(cv::Mat(), mf), Error);
  EXPECT_THROW(fast.classify(cv::Mat(10, 10, CV_8UC1), mf), Error);
  DenseClassifierParams bad;
  bad.cells_per_dim = 1;
  EXPECT_THROW(DenseClassifier(t.model, bad), Error);
  EXPECT_THROW(DenseClassifier(VisualModel{}), Error);
}

TEST(MaskRefine, LargestRegionAndHoles) {
  // Decision: ground (+1) in a big block with a 4x4 hole, a small separate ground blob, and a
  // non-ground notch at the border (not a hole).
  cv::Mat d(40, 60, CV_32F, cv::Scalar(-1.f));
  d(cv::Rect(0, 20, 60, 20)).setTo(1.f);
  d(cv::Rect(20, 28, 4, 4)).setTo(-1.f);   // hole, 16 px
  d(cv::Rect(50, 2, 3, 3)).setTo(1.f);     // blob, 9 px
  d(cv::Rect(0, 30, 5, 10)).setTo(-1.f);   // touches the border
  MaskRefineParams p;
  cv::Mat m;
  const MaskRefineResult r = refineGroundMask(d, p, m);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.regions, 2u);
  EXPECT_EQ(r.holes_filled, 1u);
  EXPECT_EQ(r.ground_before, size_t(60 * 20 - 16 - 50 + 9));
  EXPECT_EQ(r.ground_after, size_t(60 * 20 - 50));
  EXPECT_EQ(m.at<uint8_t>(29, 21), 255);  // hole filled
  EXPECT_EQ(m.at<uint8_t>(3, 51), 0);     // blob removed
  EXPECT_EQ(m.at<uint8_t>(35, 2), 0);     // border notch kept
  p.max_hole_fraction = 15.0 / (40 * 60);  // the 16-pixel hole is too big now
  refineGroundMask(d, p, m);
  EXPECT_EQ(m.at<uint8_t>(29, 21), 0);
  p.max_hole_fraction = 1;
  p.largest_region = false;
  refineGroundMask(d, p, m);
  EXPECT_EQ(m.at<uint8_t>(3, 51), 255);
  // Smoothing: an isolated one-pixel "ground" speck in non-ground vanishes.
  cv::Mat s(21, 21, CV_32F, cv::Scalar(-1.f));
  s.at<float>(10, 10) = 3.f;
  p.decision_smoothing = 5;
  refineGroundMask(s, p, m);
  EXPECT_EQ(cv::countNonZero(m), 0);
  p.decision_smoothing = 4;
  EXPECT_THROW(refineGroundMask(s, p, m), Error);
  p.decision_smoothing = 1;
  EXPECT_THROW(refineGroundMask(cv::Mat(5, 5, CV_8UC1), p, m), Error);
  // Supported regions: the blob is kept when it holds enough support pixels.
  p = MaskRefineParams{};
  p.min_support = 2;
  std::vector<cv::Point> support = {{51, 3}, {51, 4}, {30, 25}};
  MaskRefineResult sr = refineGroundMask(d, p, m, support);
  EXPECT_EQ(sr.regions_kept, 2u);
  EXPECT_EQ(m.at<uint8_t>(3, 51), 255);
  support.pop_back();
  support.pop_back();  // one support pixel: not enough
  sr = refineGroundMask(d, p, m, support);
  EXPECT_EQ(sr.regions_kept, 1u);
  EXPECT_EQ(m.at<uint8_t>(3, 51), 0);
  // Horizon: v > 10 is the ground side (0 u + 1 v - 10 > 0); with margin 2, rows < 8 go.
  p = MaskRefineParams{};
  p.largest_region = false;
  p.use_horizon = true;
  p.horizon = {0, 1, -10};
  p.horizon_margin = 2;
  const cv::Mat all_ground(20, 20, CV_32F, cv::Scalar(1.f));
  sr = refineGroundMask(all_ground, p, m);
  EXPECT_EQ(sr.above_horizon, 8u * 20u);
  EXPECT_EQ(m.at<uint8_t>(7, 5), 0);
  EXPECT_EQ(m.at<uint8_t>(8, 5), 255);
  p.horizon = {0, 0, 1};
  EXPECT_THROW(p.validate(), Error);
  EXPECT_EQ(scaledDecisionSmoothing(1920), 61);
  EXPECT_EQ(scaledDecisionSmoothing(640), 21);
}

// The refinement as the paper states it, written with OpenCV's labelling: the reference the
// run-based labelling of mask_refine.cpp must equal pixel for pixel.
cv::Mat referenceRefine(const cv::Mat& d, const MaskRefineParams& p, const std::vector<cv::Point>& support,
                        size_t& regions, size_t& holes) {
  cv::Mat ground = d > 0.f, labels, stats, c;
  const int n = cv::connectedComponentsWithStats(ground, labels, stats, c, 4, CV_32S);
  regions = size_t(n - 1);
  std::vector<size_t> hits(size_t(n), 0);
  for (const cv::Point& q : support) ++hits[size_t(labels.at<int>(q))];
  int best = 1;
  for (int i = 2; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  cv::Mat out(d.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && (l == best || (p.min_support > 0 && hits[size_t(l)] >= p.min_support))) out.at<uint8_t>(y, x) = 255;
    }
  cv::Mat other = out == 0;
  const int m = cv::connectedComponentsWithStats(other, labels, stats, c, 4, CV_32S);
  holes = 0;
  for (int i = 1; i < m; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    if (x == 0 || y == 0 || x + w == d.cols || y + h == d.rows) continue;
    if (double(stats.at<int>(i, cv::CC_STAT_AREA)) > p.max_hole_fraction * double(d.total())) continue;
    ++holes;
    out.setTo(255, labels == i);
  }
  return out;
}

TEST(MaskRefine, RunLabellingEqualsOpenCvsOnRandomMasks) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const int rows = 8 + int(rng() % 60), cols = 8 + int(rng() % 90);
    // Blobs, noise and stripes: diagonal touches (8- but not 4-connected), border regions,
    // nested holes, one-pixel runs.
    cv::Mat d(rows, cols, CV_32F, cv::Scalar(trial % 3 == 0 ? 1.f : -1.f));
    for (int k = 0; k < 12; ++k) {
      const cv::Point c(int(rng() % unsigned(cols)), int(rng() % unsigned(rows)));
      cv::circle(d, c, 1 + int(rng() % 12), cv::Scalar(rng() % 2 ? 1.f : -1.f), -1);
    }
    const int speckle = trial % 4;
    for (int k = 0; k < speckle * rows * cols / 20; ++k)
      d.at<float>(int(rng() % unsigned(rows)), int(rng() % unsigned(cols))) *= -1.f;
    MaskRefineParams p;
    p.max_hole_fraction = (trial % 5) / 40.0;
    if (trial % 2) p.min_support = 1 + rng() % 3;
    std::vector<cv::Point> support;
    for (int k = 0; k < 20; ++k) support.push_back({int(rng() % unsigned(cols)), int(rng() % unsigned(rows))});
    cv::Mat m;
    const MaskRefineResult r = refineGroundMask(d, p, m, support);
    if (r.ground_before == 0) continue;
    size_t regions = 0, holes = 0;
    const cv::Mat ref = referenceRefine(d, p, support, regions, holes);
    ASSERT_EQ(cv::countNonZero(m != ref), 0) << "trial " << trial << " (" << rows << "x" << cols << ")";
    EXPECT_EQ(r.regions, regions) << "trial " << trial;
    EXPECT_EQ(r.holes_filled, holes) << "trial " << trial;
    EXPECT_EQ(r.ground_after, size_t(cv::countNonZero(ref)));
  }
}

TEST(SelfSupSettings, DescribedDefaultsAreTheStructsAndEachFlagSetsItsField) {
  // The executable shows default_text without SelfSupParams (no OpenCV there): it must be the
  // struct's default, and each setting must reach its own field.
  testing::expectBoundToTheirFields(selfSupSettings(), selfSupSettingInfo(), SelfSupParams{});
  EXPECT_NE(testing::errorOf([] { parseSettingFlag(*findSetting(selfSupSettings(), "min_purity"), "1.5"); }), "");
}

TEST(VisualFeatureScaling, SizesAndSmoothing) {
  const VisualFeatureParams a = scaledVisualFeatureParams(640), b = scaledVisualFeatureParams(1920),
                            c = scaledVisualFeatureParams(1242);
  EXPECT_EQ(a.haar_sizes, (std::array<int, 3>{3, 7, 11}));
  EXPECT_EQ(a.smoothing, 11);
  EXPECT_EQ(b.haar_sizes, (std::array<int, 3>{9, 21, 33}));
  EXPECT_EQ(b.smoothing, 31);
  EXPECT_EQ(c.haar_sizes, (std::array<int, 3>{5, 13, 21}));
  EXPECT_EQ(c.smoothing, 19);
  // smoothing = the paper's features of the box-filtered image; the texture is the image's own.
  const cv::Mat img = twoRegionImage(9);
  VisualFeatureParams p;
  p.smoothing = 5;
  std::vector<cv::Mat> s, ref;
  computeVisualFeatures(img, p, s);
  cv::Mat blurred;
  cv::blur(img, blurred, cv::Size(5, 5), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  computeVisualFeatures(blurred, VisualFeatureParams{}, ref);
  std::vector<cv::Mat> raw;
  computeVisualFeatures(img, VisualFeatureParams{}, raw);
  for (int f = 0; f < kNumVisualFeatures; ++f)
    EXPECT_EQ(cv::norm(s[size_t(f)], (f < kNumPaperVisualFeatures ? ref : raw)[size_t(f)], cv::NORM_INF), 0.0) << f;
  p.smoothing = 4;
  EXPECT_THROW(p.validate(), Error);
}

// ---- hostile model files and calibrations (issue 13) ----------------------------------------

std::string visualError(const std::string& text) {
  try {
    VisualModel::deserialize(text);
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

std::string withLine(const std::string& text, const std::string& prefix, const std::string& line) {
  const size_t at = text.find("\n" + prefix);
  EXPECT_NE(at, std::string::npos) << prefix;
  const size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + line + text.substr(end);
}

TEST(VisualModelHostile, TruncatedModelNeedsItsFinalNewline) {
  // Was: a visual.model cut inside its last number loaded with the changed value.
  const std::string text = trained().model.serialize();
  ASSERT_EQ(text.back(), '\n');
  for (size_t cut : {size_t(1), size_t(3), size_t(6)})
    EXPECT_NE(visualError(text.substr(0, text.size() - cut)).find("does not end with a newline"), std::string::npos);
  // What serialize() writes loads back.
  EXPECT_EQ(VisualModel::deserialize(text).serialize(), text);
}

TEST(VisualModelHostile, ValuesAreValidatedOnLoad) {
  // Was: svm_gamma -1 loaded and used (the mask jumped from 25 % to 59 % ground).
  const std::string good = trained().model.serialize();
  const auto expectMsg = [](const std::string& text, const std::string& needle) {
    const std::string msg = visualError(text);
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
  };
  expectMsg(withLine(good, "svm_gamma ", "svm_gamma -1"), "svm_gamma must be > 0");
  expectMsg(withLine(good, "svm_gamma ", "svm_gamma 0"), "svm_gamma must be > 0");
  expectMsg(withLine(good, "svm_C ", "svm_C 0"), "svm_C must be > 0");
  expectMsg(withLine(good, "svm_C ", "svm_C 0x10"), "bad value for 'svm_C': '0x10'");
  expectMsg(withLine(good, "svm_bias ", "svm_bias inf"), "bad value for 'svm_bias': 'inf'");
  expectMsg(withLine(good, "scale_std ", "scale_std 1 1 1 1 0"), "scale_std values must be > 0");
  expectMsg(withLine(good, "scale_mean ", "scale_mean 1 1 1 1 nan"), "bad value for 'scale_mean': 'nan'");
  expectMsg(withLine(good, "scale_mean ", "scale_mean 1 1 1 1"), "scale_mean has 4 values, svm_dims is 5");
  expectMsg(withLine(good, "smoothing ", "smoothing 0x3"), "bad value for 'smoothing': '0x3'");
  expectMsg(withLine(good, "smoothing ", "smoothing 3.5"), "bad value for 'smoothing': '3.5'");  // was read as 3
  expectMsg(withLine(good, "smoothing ", "smoothing 4"), "smoothing");
  expectMsg(withLine(good, "haar_sizes ", "haar_sizes 3 7"), "'haar_sizes' needs 3 values, got 2");
  expectMsg(withLine(good, "haar_sizes ", "haar_sizes 3 7 99"), "visual model:");
  expectMsg(withLine(good, "features ", "features R G B nope haar_v3"), "unknown visual feature 'nope'");
  expectMsg(withLine(good, "svm_kernel ", "svm_kernel linear"), "svm_weights");
  // Duplicate keys (was: the last one silently won).
  expectMsg(withLine(good, "smoothing ", "smoothing 1\nsmoothing 3"), "duplicate key 'smoothing'");
  expectMsg(withLine(good, "svm_gamma ", "svm_gamma 1\nsvm_gamma 0.1"), "duplicate key 'svm_gamma'");
  expectMsg(withLine(good, "features ", "features R\nfeatures G"), "duplicate key 'features'");
}

TEST(VisualModelHostile, ControlBytesInKeysStayOneCleanLine) {
  const std::string good = trained().model.serialize();
  const std::string msg = visualError(withLine(good, "smoothing ", "smoothing 1\nsm\x03oothing 3"));
  for (unsigned char c : msg) EXPECT_FALSE(c < 0x20 || c == 0x7f) << msg;
  EXPECT_NE(msg.find("unknown key 'sm\\x03oothing'"), std::string::npos) << msg;
}

TEST(SelfSupHostile, CalibrationOfAnotherImageSizeIsNamedNotTheScan) {
  // Was: a 2x2 image with KITTI's calibration gave "no LIDAR point in view" (blaming the scan).
  const GroundModel gm = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  Scan scan;
  for (float x = 2.f; x < 20.f; x += 0.5f)
    for (float y = -5.f; y < 5.f; y += 0.5f) scan.points.push_back({x, y, -1.7f, 0.f});
  CameraModel cam;
  cam.width = cam.height = 2;  // readKittiCalib takes the size from the image
  cam.fx = cam.fy = 707.0493;
  cam.cx = 604.0814;
  cam.cy = 180.5066;
  Eigen::Matrix<double, 3, 4> P;
  P << 707.0493, 0, 604.0814, 45.75831, 0, 707.0493, 180.5066, -0.3454157, 0, 0, 1, 0.004981016;
  Eigen::Matrix<double, 3, 4> Rt;
  Rt << 0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0;  // LIDAR x forward -> camera z
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRows<3>() = Rt;
  cam.P = P * T;
  const cv::Mat img(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));
  try {
    runSelfSupervised(scan, gm, cam, img, SelfSupParams{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("calibration"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2x2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("principal point (604.081, 180.507)"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("no LIDAR point"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace terramap
