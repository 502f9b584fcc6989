// Tests of binaryMetrics (precision / recall / F1, ISPRS Type I / II) and groundTruthFromClasses.
#include "terramap/learning/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

TEST(BinaryMetrics, HandMadeExample) {
  // truth: 1 ground, 0 non-ground, >1 ignored. pred: 1 ground, 0 / 2 not ground.
  //   idx  truth pred  -> outcome
  //   0    1     1        TP
  //   1    1     1        TP
  //   2    1     1        TP
  //   3    1     0        FN
  //   4    1     2        FN (not classified counts as not ground)
  //   5    0     0        TN
  //   6    0     2        TN
  //   7    0     0        TN
  //   8    0     1        FP
  //   9    2     1        ignored
  //   10   7     0        ignored
  //   11   0     0        TN
  const std::vector<uint32_t> truth{1, 1, 1, 1, 1, 0, 0, 0, 0, 2, 7, 0};
  const std::vector<uint32_t> pred{1, 1, 1, 0, 2, 0, 2, 0, 1, 1, 0, 0};
  const BinaryMetrics m = binaryMetrics(pred, truth);
  EXPECT_EQ(m.tp, 3u);
  EXPECT_EQ(m.fn, 2u);
  EXPECT_EQ(m.tn, 4u);
  EXPECT_EQ(m.fp, 1u);
  EXPECT_EQ(m.ignored, 2u);
  EXPECT_EQ(m.total(), 10u);
  EXPECT_DOUBLE_EQ(m.precision(), 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(m.recall(), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(m.f1(), 2 * 0.75 * 0.6 / (0.75 + 0.6));  // = 2/3
  EXPECT_NEAR(m.f1(), 2.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(m.accuracy(), 7.0 / 10.0);
  EXPECT_DOUBLE_EQ(m.typeI(), 2.0 / 5.0);   // ground rejected / all ground
  EXPECT_DOUBLE_EQ(m.typeII(), 1.0 / 5.0);  // non-ground accepted / all non-ground
  EXPECT_DOUBLE_EQ(m.totalError(), 3.0 / 10.0);
}

TEST(BinaryMetrics, LargeTruthValuesAndPredictionValues) {
  // Any truth above 1 is ignored, including the top of the range; any prediction other
  // than 1 is "not ground", including large values.
  const std::vector<uint32_t> truth{0xFFFFFFFFu, 3, 1, 0, 1};
  const std::vector<uint32_t> pred{1, 1, 0xFFFFFFFFu, 5, 1};
  const BinaryMetrics m = binaryMetrics(pred, truth);
  EXPECT_EQ(m.ignored, 2u);
  EXPECT_EQ(m.tp, 1u);
  EXPECT_EQ(m.fn, 1u);
  EXPECT_EQ(m.tn, 1u);
  EXPECT_EQ(m.fp, 0u);
}

TEST(BinaryMetrics, EmptyAndDegenerate) {
  const BinaryMetrics e = binaryMetrics({}, {});
  EXPECT_EQ(e.total(), 0u);
  EXPECT_EQ(e.precision(), 0.0);
  EXPECT_EQ(e.recall(), 0.0);
  EXPECT_EQ(e.f1(), 0.0);
  EXPECT_EQ(e.accuracy(), 0.0);
  EXPECT_EQ(e.typeI(), 0.0);
  EXPECT_EQ(e.typeII(), 0.0);
  EXPECT_EQ(e.totalError(), 0.0);
  // All ignored.
  const BinaryMetrics i = binaryMetrics({1, 0}, {2, 2});
  EXPECT_EQ(i.ignored, 2u);
  EXPECT_EQ(i.total(), 0u);
  // Perfect.
  const BinaryMetrics p = binaryMetrics({1, 0, 1}, {1, 0, 1});
  EXPECT_EQ(p.f1(), 1.0);
  EXPECT_EQ(p.totalError(), 0.0);
  // Nothing predicted ground: precision and F1 are 0, Type I is 1.
  const BinaryMetrics n = binaryMetrics({0, 0, 2}, {1, 1, 0});
  EXPECT_EQ(n.precision(), 0.0);
  EXPECT_EQ(n.f1(), 0.0);
  EXPECT_EQ(n.typeI(), 1.0);
  EXPECT_EQ(n.typeII(), 0.0);
}

TEST(BinaryMetrics, SizeMismatchThrows) {
  EXPECT_THROW(binaryMetrics({1, 0}, {1}), Error);
  EXPECT_THROW(binaryMetrics({}, {1}), Error);
  try {
    binaryMetrics({1, 0, 1}, {1});
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find('3'), std::string::npos) << msg;
    EXPECT_NE(msg.find('1'), std::string::npos) << msg;
  }
}

TEST(GroundTruthFromClasses, Mapping) {
  // RELLIS-3D ground classes {1, 3, 10, 23, 31, 33}, class 0 ignored.
  const std::vector<uint32_t> ground{1, 3, 10, 23, 31, 33}, ignore{0};
  const std::vector<uint32_t> classes{0, 1, 2, 3, 4, 10, 23, 31, 33, 34, 17, 0, 65535};
  EXPECT_EQ(groundTruthFromClasses(classes, ground, ignore),
            (std::vector<uint32_t>{2, 1, 0, 1, 0, 1, 1, 1, 1, 0, 0, 2, 0}));
  // Ignore takes precedence over ground.
  EXPECT_EQ(groundTruthFromClasses({1, 2, 3}, {1, 2}, {2}), (std::vector<uint32_t>{1, 2, 0}));
  // No ignore list: every non-ground class is 0.
  EXPECT_EQ(groundTruthFromClasses({0, 1, 5}, {1}, {}), (std::vector<uint32_t>{0, 1, 0}));
  EXPECT_TRUE(groundTruthFromClasses({}, {1}, {0}).empty());
  // Combined with binaryMetrics: ignored classes do not count.
  const auto truth = groundTruthFromClasses({0, 1, 4, 1}, {1}, {0});
  const BinaryMetrics m = binaryMetrics({1, 1, 1, 0}, truth);
  EXPECT_EQ(m.ignored, 1u);
  EXPECT_EQ(m.tp, 1u);
  EXPECT_EQ(m.fp, 1u);
  EXPECT_EQ(m.fn, 1u);
}

}  // namespace
}  // namespace terramap

namespace terramap {
namespace {

TEST(Roc, AreaAndEnds) {
  const std::vector<float> s = {0.9f, 0.8f, 0.7f, 0.6f, 0.5f, 0.4f};
  const RocCurve perfect = rocCurve(s, {1, 1, 1, -1, -1, -1});
  EXPECT_DOUBLE_EQ(perfect.auc, 1.0);
  EXPECT_EQ(perfect.positives, 3u);
  EXPECT_EQ(perfect.negatives, 3u);
  ASSERT_GE(perfect.points.size(), 2u);
  EXPECT_EQ(perfect.points.front().fpr, 0.0);
  EXPECT_EQ(perfect.points.front().tpr, 0.0);
  EXPECT_EQ(perfect.points.back().fpr, 1.0);
  EXPECT_EQ(perfect.points.back().tpr, 1.0);
  EXPECT_DOUBLE_EQ(rocCurve(s, {-1, -1, -1, 1, 1, 1}).auc, 0.0);
  // One swap among 3 x 3 pairs: AUC 8/9.
  EXPECT_NEAR(rocCurve(s, {1, 1, -1, 1, -1, -1}).auc, 8.0 / 9.0, 1e-12);
  // All scores tied: the diagonal.
  EXPECT_NEAR(rocCurve(std::vector<float>(6, 0.f), {1, -1, 1, -1, 1, -1}).auc, 0.5, 1e-12);
  // Thresholds fall between distinct scores.
  EXPECT_NEAR(perfect.points[3].threshold, 0.65, 1e-6);
  EXPECT_NEAR(perfect.points[3].tpr, 1.0, 1e-12);
  EXPECT_NEAR(perfect.points[3].fpr, 0.0, 1e-12);
  // Thinning keeps the ends and the area.
  std::vector<float> many(1000);
  std::vector<int8_t> lab(1000);
  for (size_t i = 0; i < many.size(); ++i) {
    many[i] = float(i);
    lab[i] = (i % 3 == 0) ? 1 : -1;
  }
  const RocCurve thin = rocCurve(many, lab, 50), full = rocCurve(many, lab, 5000);
  EXPECT_EQ(thin.points.size(), 50u);
  EXPECT_DOUBLE_EQ(thin.auc, full.auc);
  EXPECT_EQ(thin.points.back().fpr, 1.0);
  EXPECT_THROW(rocCurve({0.f}, {1, 1}), Error);
  EXPECT_THROW(rocCurve({0.f, 1.f}, {1, 1}), Error);
  EXPECT_THROW(rocCurve({std::nanf(""), 1.f}, {1, -1}), Error);
}

TEST(BinaryMetrics, IoU) {
  BinaryMetrics m;
  m.tp = 6;
  m.fp = 2;
  m.fn = 2;
  m.tn = 10;
  EXPECT_DOUBLE_EQ(m.iou(), 0.6);
  EXPECT_DOUBLE_EQ(BinaryMetrics{}.iou(), 0.0);
}

}  // namespace
}  // namespace terramap
