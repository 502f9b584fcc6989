// Tests of binaryMetrics (precision / recall / F1, ISPRS Type I / II), groundTruthFromClasses,
// maskMetrics (ground / non-ground IoU, mIoU on plain image rows) and the best-row oracle.
#include "terramap/learning/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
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

TEST(BinaryMetrics, NonGroundIouAndMiou) {
  BinaryMetrics m;
  m.tp = 6;
  m.fp = 2;
  m.fn = 2;
  m.tn = 10;
  EXPECT_DOUBLE_EQ(m.nonGroundIou(), 10.0 / 14.0);
  EXPECT_DOUBLE_EQ(m.miou(), 0.5 * (0.6 + 10.0 / 14.0));
  EXPECT_DOUBLE_EQ(m.predictedGroundShare(), 8.0 / 20.0);
  EXPECT_DOUBLE_EQ(m.truthGroundShare(), 8.0 / 20.0);
  // Truth and prediction all ground: the non-ground class is absent from both and left out.
  BinaryMetrics all;
  all.tp = 5;
  EXPECT_DOUBLE_EQ(all.nonGroundIou(), 0.0);
  EXPECT_DOUBLE_EQ(all.miou(), 1.0);
  // Truth all non-ground, prediction all ground: both IoUs 0.
  BinaryMetrics wrong;
  wrong.fp = 5;
  EXPECT_DOUBLE_EQ(wrong.miou(), 0.0);
  // A line calling everything ground on a half-obstacle truth: accuracy 0.5, mIoU 0.25.
  BinaryMetrics line;
  line.tp = 5;
  line.fp = 5;
  EXPECT_DOUBLE_EQ(line.accuracy(), 0.5);
  EXPECT_DOUBLE_EQ(line.miou(), 0.25);
  EXPECT_DOUBLE_EQ(BinaryMetrics{}.miou(), 0.0);
}

TEST(MaskMetrics, HandMadeImageWithStrides) {
  // truth 4x3, rows 5 bytes apart (the 5th byte is padding, never read: 99); 2 and 7 are ignored.
  const std::vector<uint8_t> truth = {0, 0, 2, 0, 99,  //
                                      1, 0, 1, 1, 99,  //
                                      1, 1, 1, 7, 99};
  // mask rows 6 bytes apart; > 127 is ground (128 counts, 127 would not).
  const std::vector<uint8_t> mask = {0,   255, 0,   0,   9, 9,  //
                                     255, 0,   0,   255, 9, 9,  //
                                     255, 255, 128, 0,   9, 9};
  // row 0: TN FP ign TN; row 1: TP TN FN TP; row 2: TP TP TP ign.
  const BinaryMetrics m = maskMetrics({mask.data(), 4, 3, 6}, {truth.data(), 4, 3, 5});
  EXPECT_EQ(m.tp, 5u);
  EXPECT_EQ(m.fp, 1u);
  EXPECT_EQ(m.tn, 3u);
  EXPECT_EQ(m.fn, 1u);
  EXPECT_EQ(m.ignored, 2u);
  EXPECT_DOUBLE_EQ(m.accuracy(), 0.8);
  EXPECT_DOUBLE_EQ(m.iou(), 5.0 / 7.0);
  EXPECT_DOUBLE_EQ(m.nonGroundIou(), 0.6);
  EXPECT_DOUBLE_EQ(m.miou(), 0.5 * (5.0 / 7.0 + 0.6));
  EXPECT_DOUBLE_EQ(m.precision(), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.recall(), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.predictedGroundShare(), 0.6);
  // Wrong sizes and bad strides are refused; an empty image scores nothing.
  EXPECT_THROW(maskMetrics({mask.data(), 4, 2, 6}, {truth.data(), 4, 3, 5}), Error);
  EXPECT_THROW(maskMetrics({mask.data(), 4, 3, 3}, {truth.data(), 4, 3, 5}), Error);
  EXPECT_THROW(maskMetrics({nullptr, 4, 3, 6}, {truth.data(), 4, 3, 5}), Error);
  EXPECT_THROW(maskMetrics({mask.data(), -4, 3, 6}, {truth.data(), -4, 3, 5}), Error);
  EXPECT_EQ(maskMetrics({nullptr, 0, 0, 0}, {nullptr, 0, 0, 0}).total(), 0u);
}

TEST(BestRowOracle, HandComputed) {
  // Ground rises towards the bottom right. Per row (ground, non-ground): (0,3) (1,2) (2,1) (3,0).
  //   r = 0 all ground:  TP 6 FP 6 TN 0 FN 0 -> IoU 1/2, 0     -> mIoU 0.25
  //   r = 1:             TP 6 FP 3 TN 3 FN 0 -> 2/3, 1/2       -> 0.5833
  //   r = 2:             TP 5 FP 1 TN 5 FN 1 -> 5/7, 5/7       -> 0.7143 (best)
  //   r = 3:             TP 3 FP 0 TN 6 FN 3 -> 1/2, 2/3       -> 0.5833
  //   r = 4 no ground:   TP 0 FP 0 TN 6 FN 6 -> 0, 1/2         -> 0.25
  const std::vector<uint8_t> truth = {0, 0, 0,  //
                                      0, 0, 1,  //
                                      1, 0, 1,  //
                                      1, 1, 1};
  const BestRowResult r = bestRowOracle({truth.data(), 3, 4, 3});
  EXPECT_EQ(r.row, 2);
  EXPECT_DOUBLE_EQ(r.metrics.miou(), 5.0 / 7.0);
  EXPECT_DOUBLE_EQ(r.metrics.accuracy(), 10.0 / 12.0);
  EXPECT_EQ(r.metrics.tp, 5u);
  EXPECT_EQ(r.metrics.fp, 1u);
  EXPECT_EQ(r.metrics.tn, 5u);
  EXPECT_EQ(r.metrics.fn, 1u);
  EXPECT_EQ(r.metrics.ignored, 0u);
}

TEST(BestRowOracle, EdgesAndTies) {
  // All ground: row 0 (everything ground) is perfect.
  const std::vector<uint8_t> ground(6, 1);
  BestRowResult r = bestRowOracle({ground.data(), 3, 2, 3});
  EXPECT_EQ(r.row, 0);
  EXPECT_DOUBLE_EQ(r.metrics.miou(), 1.0);
  // All non-ground: row = height (nothing ground).
  const std::vector<uint8_t> none(6, 0);
  r = bestRowOracle({none.data(), 3, 2, 3});
  EXPECT_EQ(r.row, 2);
  EXPECT_DOUBLE_EQ(r.metrics.miou(), 1.0);
  // An ignored top row: rows 0 and 1 score the same; the smaller wins.
  const std::vector<uint8_t> tie = {7, 7, 1, 1};
  r = bestRowOracle({tie.data(), 2, 2, 2});
  EXPECT_EQ(r.row, 0);
  EXPECT_EQ(r.metrics.ignored, 2u);
  EXPECT_DOUBLE_EQ(r.metrics.miou(), 1.0);
  // Nothing counted: no row.
  r = bestRowOracle({tie.data(), 2, 1, 2});
  EXPECT_EQ(r.row, -1);
  EXPECT_EQ(r.metrics.total(), 0u);
  EXPECT_EQ(bestRowOracle({nullptr, 0, 0, 0}).row, -1);
  EXPECT_THROW(bestRowOracle({tie.data(), 2, 2, 1}), Error);
}

TEST(BestRowOracle, MatchesBruteForce) {
  // Random truths (with ignored pixels) against every row mask scored by maskMetrics.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int W = 1 + int(rng() % 9), H = 1 + int(rng() % 9);
    std::vector<uint8_t> truth(size_t(W * H));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const unsigned v = rng() % 10;  // ground likelier further down
        truth[size_t(y * W + x)] = v == 0 ? 2 : (int(v) < 2 + 7 * y / H ? 1 : 0);
      }
    const BestRowResult best = bestRowOracle({truth.data(), W, H, size_t(W)});
    double brute = -1;
    int brute_row = -1;
    for (int r = 0; r <= H; ++r) {
      std::vector<uint8_t> mask(size_t(W * H), 0);
      for (int y = r; y < H; ++y)
        for (int x = 0; x < W; ++x) mask[size_t(y * W + x)] = 255;
      const BinaryMetrics m = maskMetrics({mask.data(), W, H, size_t(W)}, {truth.data(), W, H, size_t(W)});
      if (m.total() && m.miou() > brute) brute = m.miou(), brute_row = r;
      if (r == best.row) {
        EXPECT_EQ(m.tp, best.metrics.tp) << trial;
        EXPECT_EQ(m.fp, best.metrics.fp) << trial;
        EXPECT_EQ(m.tn, best.metrics.tn) << trial;
        EXPECT_EQ(m.fn, best.metrics.fn) << trial;
      }
    }
    EXPECT_EQ(best.row, brute_row) << trial;
    if (brute_row >= 0) {
      EXPECT_DOUBLE_EQ(best.metrics.miou(), brute) << trial;
    }
  }
}

}  // namespace
}  // namespace terramap
