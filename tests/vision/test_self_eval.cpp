// Self-evaluation (Zhou et al. 2012 §7.1, eq. 17-20) and the bounded training database (§7.2,
// eq. 21-22).
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/vision/self_eval.hpp"
#include "terramap/vision/training_database.hpp"

namespace terramap {
namespace {

/// A decision map: ground (+1) below row 100, non-ground (-1) above; then the given patches.
cv::Mat scene() {
  cv::Mat d(200, 300, CV_32F, cv::Scalar(-1.f));
  d.rowRange(100, 200).setTo(1.f);
  return d;
}

TEST(SelfEval, AgreementGivesZeroRates) {
  cv::Mat morph;
  const SelfEvalResult r = selfEvaluate(scene(), SelfEvalParams{}, morph);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.eafp, 0.0);
  EXPECT_EQ(r.eafn, 0.0);
  EXPECT_EQ(r.eaf, 0.0);
  EXPECT_EQ(r.ground_region, 100u * 300u);
  EXPECT_EQ(r.non_ground_region, 100u * 300u);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(cv::countNonZero(morph.rowRange(100, 200)), 100 * 300);
  EXPECT_EQ(cv::countNonZero(morph.rowRange(0, 100)), 0);
}

TEST(SelfEval, HoleAndIslandGiveEq17To19) {
  cv::Mat d = scene();
  d(cv::Rect(100, 130, 50, 50)).setTo(-1.f);  // a hole inside the ground: filled (EAFP)
  d(cv::Rect(20, 10, 60, 60)).setTo(1.f);     // an island of ground in the non-ground: removed (EAFN)
  SelfEvalParams p;
  p.boundary_px = 5;
  p.candidate_step = 1;
  cv::Mat morph;
  const SelfEvalResult r = selfEvaluate(d, p, morph);
  EXPECT_EQ(r.filled, 2500u);
  EXPECT_EQ(r.removed, 3600u);
  EXPECT_DOUBLE_EQ(r.eafp, 2500.0 / 30000.0);   // (17): the ground region is the whole lower half
  EXPECT_DOUBLE_EQ(r.eafn, 3600.0 / 30000.0);   // (18)
  EXPECT_DOUBLE_EQ(r.eaf, 6100.0 / 60000.0);    // (19)
  EXPECT_EQ(morph.at<uint8_t>(150, 120), 255);  // the hole is ground after the morphology
  EXPECT_EQ(morph.at<uint8_t>(40, 50), 0);      // the island is not
  // Candidates: the hole's and the island's interiors beyond 5 px of the morphological boundary
  // (which is the half-image line: a filled hole and a removed island leave no boundary).
  size_t g = 0, n = 0;
  for (const SelfEvalCandidate& c : r.candidates) {
    if (c.label > 0) {
      ++g;
      EXPECT_TRUE(cv::Rect(100, 130, 50, 50).contains({c.u, c.v}));
      EXPECT_LT(c.decision, 0.f);
    } else {
      ++n;
      EXPECT_TRUE(cv::Rect(20, 10, 60, 60).contains({c.u, c.v}));
    }
  }
  EXPECT_EQ(g, 2500u);
  EXPECT_EQ(n, 3600u);

  // Holes only: no island candidates.
  p.island_candidates = false;
  const SelfEvalResult h = selfEvaluate(d, p, morph);
  for (const SelfEvalCandidate& c : h.candidates) EXPECT_GT(c.label, 0);
  EXPECT_EQ(h.candidates.size(), 2500u);
}

TEST(SelfEval, BoundaryExclusionAndGrid) {
  cv::Mat d = scene();
  d(cv::Rect(100, 130, 50, 50)).setTo(-1.f);
  SelfEvalParams p;
  p.candidate_step = 1;
  p.boundary_px = 20;  // the hole lies 30 px below the boundary: all its pixels count
  cv::Mat morph;
  EXPECT_EQ(selfEvaluate(d, p, morph).candidates.size(), 2500u);
  p.boundary_px = 40;  // now rows 130..139 are within 40 px of row 100
  EXPECT_EQ(selfEvaluate(d, p, morph).candidates.size(), 50u * 40u);
  p.boundary_px = 20;
  p.candidate_step = 5;
  EXPECT_EQ(selfEvaluate(d, p, morph).candidates.size(), 10u * 10u);
}

TEST(SelfEval, RejectsBadInput) {
  cv::Mat morph;
  EXPECT_THROW(selfEvaluate(cv::Mat(), SelfEvalParams{}, morph), Error);
  EXPECT_THROW(selfEvaluate(cv::Mat(10, 10, CV_8U, cv::Scalar(0)), SelfEvalParams{}, morph), Error);
  SelfEvalParams p;
  p.boundary_px = -1;
  EXPECT_THROW(p.validate(), Error);
  p = SelfEvalParams{};
  p.candidate_step = 0;
  EXPECT_THROW(p.validate(), Error);
}

/// A linear SVM on one feature: ground when x > 0.
SvmModel lineModel() {
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int i = -50; i <= 50; ++i) {
    if (i == 0) continue;
    X.push_back(float(i));
    y.push_back(i > 0 ? 1 : -1);
  }
  SvmModel m;
  m.train(X, y, 1, SvmParams{});
  return m;
}

TEST(TrainingDatabase, ResetKeepsAStratifiedSubset) {
  TrainingDatabaseParams p;
  p.capacity = 100;
  p.max_new = 10;
  TrainingDatabase db(1, p);
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int i = 0; i < 400; ++i) {
    X.push_back(float(i));
    y.push_back(i < 300 ? 1 : -1);
  }
  db.reset(X, y);
  EXPECT_EQ(db.size(), 100u);
  EXPECT_EQ(db.count(1), 75u);
  EXPECT_EQ(db.count(-1), 25u);
  db.reset({1.f, 2.f}, {1, -1});
  EXPECT_EQ(db.size(), 2u);
  p.balance_classes = true;  // equal numbers of each class
  TrainingDatabase bal(1, p);
  bal.reset(X, y);
  EXPECT_EQ(bal.count(1), 50u);
  EXPECT_EQ(bal.count(-1), 50u);
  EXPECT_THROW(db.reset({1.f}, {1, -1}), Error);
}

TEST(TrainingDatabase, UpdateAddsMostMisclassifiedAndDropsFarthest) {
  const SvmModel m = lineModel();
  TrainingDatabaseParams p;
  p.capacity = 60;
  p.max_new = 4;
  TrainingDatabase db(1, p);
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int i = 1; i <= 30; ++i) {  // 30 ground rows at x = 1..30, 30 non-ground at -1..-30
    X.push_back(float(i));
    y.push_back(1);
    X.push_back(float(-i));
    y.push_back(-1);
  }
  db.reset(X, y);
  ASSERT_EQ(db.size(), 60u);
  // Candidates labelled ground at x = -1 .. -6 (misclassified, D < 0) and one already right.
  const std::vector<float> cx{-1.f, -2.f, -3.f, -4.f, -5.f, -6.f, 31.f};
  const std::vector<int8_t> cy(cx.size(), int8_t(1));
  const TrainingDatabaseUpdate u = db.update(cx, cy, m);
  EXPECT_EQ(u.candidates, 7u);
  EXPECT_EQ(u.added, 4u);    // max_new, the most negative D first: -6, -5, -4, -3
  EXPECT_EQ(u.removed, 4u);  // full: as many old ground rows leave, the farthest (x = 27..30)
  EXPECT_EQ(u.size, 60u);
  EXPECT_EQ(db.count(1), 30u);
  EXPECT_EQ(db.count(-1), 30u);
  std::vector<float> ground_x;
  for (size_t i = 0; i < db.size(); ++i)
    if (db.labels()[i] > 0) ground_x.push_back(db.rows()[i]);
  for (float v : {-6.f, -5.f, -4.f, -3.f}) EXPECT_NE(std::find(ground_x.begin(), ground_x.end(), v), ground_x.end());
  for (float v : {27.f, 28.f, 29.f, 30.f, -2.f, 31.f})
    EXPECT_EQ(std::find(ground_x.begin(), ground_x.end(), v), ground_x.end()) << v;
  EXPECT_NE(std::find(ground_x.begin(), ground_x.end(), 26.f), ground_x.end());
  // keep_correct: a correctly classified row may join as well.
  const TrainingDatabaseUpdate none = db.update({31.f}, {1}, m);
  EXPECT_EQ(none.added, 0u);
  EXPECT_EQ(none.removed, 0u);
  const TrainingDatabaseUpdate k = db.update({31.f}, {1}, m, true);
  EXPECT_EQ(k.added, 1u);
}

TEST(TrainingDatabase, RejectsBadParams) {
  TrainingDatabaseParams p;
  p.capacity = 10;
  EXPECT_THROW(TrainingDatabase(1, p), Error);
  p = TrainingDatabaseParams{};
  p.max_new = p.capacity + 1;
  EXPECT_THROW(p.validate(), Error);
  EXPECT_THROW(TrainingDatabase(0, TrainingDatabaseParams{}), Error);
}

}  // namespace
}  // namespace terramap

namespace terramap {
namespace {

TEST(SelfEval, MorphologyIsTheRefinementOfTheSameDecision) {
  // The self-evaluation's morphological mask is refineGroundMask's on the same decision map,
  // parameters and support (smoothing, horizon, supported regions besides the largest).
  cv::Mat d(120, 200, CV_32F, cv::Scalar(-1.f));
  d(cv::Rect(10, 60, 80, 50)).setTo(1.f);    // the largest region
  d(cv::Rect(120, 70, 40, 30)).setTo(1.f);   // a smaller one, supported
  d(cv::Rect(170, 20, 20, 20)).setTo(1.f);   // above the horizon
  SelfEvalParams p;
  p.morphology.decision_smoothing = 9;
  p.morphology.min_support = 5;
  p.morphology.use_horizon = true;
  p.morphology.horizon = {0.0, 1.0, -50.0};  // v > 50 is the ground side
  p.morphology.horizon_margin = 2;
  std::vector<cv::Point> support;
  for (int k = 0; k < 10; ++k) support.emplace_back(130 + k, 85);
  cv::Mat morph, refined;
  selfEvaluate(d, p, morph, support);
  refineGroundMask(d, p.morphology, refined, support);
  EXPECT_EQ(cv::countNonZero(morph != refined), 0);
  EXPECT_GT(cv::countNonZero(refined(cv::Rect(120, 70, 40, 30))), 0);
}

}  // namespace
}  // namespace terramap
