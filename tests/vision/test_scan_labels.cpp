// The scan's label image (scan_labels.hpp): rows widened, rings bridged along columns, obstacle
// gaps bridged along columns and rows (one surface), and over ground seen through them; and the
// training-set parameters of the scan's labels.
#include "terramap/vision/scan_labels.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace terramap {
namespace {

/// Non-ground pixels of a vertical strip (columns u .. u+1, rows v0 .. v1) at depth d.
void strip(std::vector<TrainingPixel>& px, int u, int v0, int v1, float d, int8_t label = -1) {
  for (int v = v0; v <= v1; ++v)
    for (int x = u; x <= u + 1; ++x) px.push_back({x, v, label, d, int32_t(px.size())});
}

/// Two pillars (columns 10-11 and 40-41, rows 20-30, at depths `left` and `right`), optionally a
/// ground strip between them (columns 25-26) at depth `between` (0 = none), labelled with
/// obstacle_gap `og`; returns the labels of row 25 at columns 18, 25 and 33.
std::vector<int> pillars(float left, float right, float between, int og = 30) {
  std::vector<TrainingPixel> px;
  strip(px, 10, 20, 30, left);
  strip(px, 40, 20, 30, right);
  if (between > 0) strip(px, 25, 20, 30, between, 1);
  const cv::Mat l = lidarLabelImage(px, 0, 5, og, cv::Size(100, 60));
  EXPECT_EQ(l.at<uint8_t>(25, 60), 0);  // beyond the last pillar: nothing
  EXPECT_EQ(l.at<uint8_t>(35, 25), 0);  // below the strips: nothing
  return {l.at<uint8_t>(25, 18), l.at<uint8_t>(25, 25), l.at<uint8_t>(25, 33)};
}

TEST(LidarLabelImage, RowsBridgeOneSurfaceOnly) {
  using L = std::vector<int>;
  // A car's side seen across its window: the pillars return (3 and 3.2 m), the glass between
  // them returns nothing. The row bridge makes the window non-ground.
  EXPECT_EQ(pillars(3.f, 3.2f, 0), (L{2, 2, 2}));
  // Two surfaces at different depths (a pillar at 3 m, a wall at 10 m): not bridged.
  EXPECT_EQ(pillars(3.f, 10.f, 0), (L{0, 0, 0}));
  // A ground return between them at their depth (the ground seen in the gap between two
  // objects): no bridge across it.
  EXPECT_EQ(pillars(3.f, 3.f, 3.4f), (L{0, 1, 0}));
  // Farther than the surface on both sides (8 m behind pillars at 3 m): seen through its glass,
  // the window is the obstacle.
  EXPECT_EQ(pillars(3.f, 3.f, 8.f), (L{2, 2, 2}));
  // Farther apart than obstacle_gap: not bridged (the pillars' inner columns are 11 and 40).
  EXPECT_EQ(pillars(3.f, 3.f, 0, 28), (L{0, 0, 0}));
  EXPECT_EQ(pillars(3.f, 3.f, 0, 29), (L{2, 2, 2}));
}

TEST(LidarLabelImage, ColumnsBridgeRingsAndObstacleGaps) {
  const cv::Size size(50, 80);
  std::vector<TrainingPixel> px;
  // Ground rings 6 rows apart in column 5 (gap 8 bridges them), an obstacle above ground in column
  // 20 with a gap of 7 (split half and half), two obstacle returns 15 rows apart in column 30
  // (bridged by obstacle_gap 20, not by gap 8).
  for (int v : {50, 56, 62}) px.push_back({5, v, 1, 10.f, 0});
  px.push_back({20, 40, -1, 5.f, 0});
  px.push_back({20, 47, 1, 5.f, 0});
  px.push_back({30, 20, -1, 4.f, 0});
  px.push_back({30, 35, -1, 4.f, 0});
  const cv::Mat l = lidarLabelImage(px, 0, 8, 20, size);
  for (int v = 50; v <= 62; ++v) EXPECT_EQ(l.at<uint8_t>(v, 5), 1) << v;
  EXPECT_EQ(l.at<uint8_t>(49, 5), 0);
  EXPECT_EQ(l.at<uint8_t>(42, 20), 2);
  EXPECT_EQ(l.at<uint8_t>(45, 20), 1);
  for (int v = 20; v <= 35; ++v) EXPECT_EQ(l.at<uint8_t>(v, 30), 2) << v;
  // A column with ground seen between two obstacle returns: bridged when the ground lies behind
  // both (a window: the door below, the roof above), not when it is nearer (the road in front of a
  // wall, under a bumper).
  {
    std::vector<TrainingPixel> q{{40, 20, -1, 4.f, 0}, {40, 28, 1, 12.f, 0}, {40, 36, -1, 4.2f, 0},
                                 {45, 20, -1, 9.f, 0}, {45, 28, 1, 6.f, 0}, {45, 36, -1, 4.f, 0}};
    const cv::Mat c = lidarLabelImage(q, 0, 3, 20, size);
    for (int v = 20; v <= 36; ++v) EXPECT_EQ(c.at<uint8_t>(v, 40), 2) << v;
    EXPECT_EQ(c.at<uint8_t>(28, 45), 1);
    EXPECT_EQ(c.at<uint8_t>(24, 45), 0);  // more than gap 3 from either label
  }
  // Widened by r along rows; an obstacle wins the pixel over ground.
  px.push_back({6, 56, -1, 3.f, 0});
  const cv::Mat w = lidarLabelImage(px, 2, 8, 20, size);
  EXPECT_EQ(w.at<uint8_t>(56, 8), 2);
  EXPECT_EQ(w.at<uint8_t>(56, 3), 1);
  EXPECT_EQ(w.at<uint8_t>(50, 7), 1);
}

TEST(ScanLabelParams, EveryPointNoPurityObstaclesOcclude) {
  TrainingSetParams training;
  training.tin.t1 = 0.3;
  training.tin.t2 = 0.03;
  training.occlusion_radius = 2;
  training.purity_radius = 7;
  training.min_purity = 0.5;
  TrainingSetParams p = scanLabelParams(training, 0.15);
  EXPECT_EQ(p.tin.t1, 0.15);
  EXPECT_EQ(p.tin.t2, 0.03);
  EXPECT_EQ(p.min_purity, 0.0);
  EXPECT_EQ(p.occlusion_radius, 7);
  EXPECT_TRUE(p.ground_occluded_by_obstacles_only);
  EXPECT_NO_THROW(p.validate());
  // A T1 below the training T2 keeps T2 under it (eq. 16 needs T1 > T2).
  p = scanLabelParams(training, 0.02);
  EXPECT_EQ(p.tin.t1, 0.02);
  EXPECT_EQ(p.tin.t2, 0.01);
  EXPECT_NO_THROW(p.validate());
  // The training T1 wins when it is the lower.
  training.tin.t1 = 0.1;
  EXPECT_EQ(scanLabelParams(training, 0.15).tin.t1, 0.1);
}

}  // namespace
}  // namespace terramap
