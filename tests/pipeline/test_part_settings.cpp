// Every Params struct that no command shows whole has its own settings table too (the parts the
// commands' tables are made of, and the algorithms a library or binding user configures): each
// setting reaches its own field, its default is the struct's, and validate() takes what the table
// takes and refuses what it refuses (tests/settings_check.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "settings_check.hpp"
#include "terramap/geometry/column_grid.hpp"
#include "terramap/geometry/ground_features.hpp"
#include "terramap/geometry/smrf.hpp"
#include "terramap/geometry/tin.hpp"
#include "terramap/learning/feature_selection.hpp"
#include "terramap/learning/fuzzy_svm.hpp"
#include "terramap/learning/mean_shift.hpp"
#include "terramap/learning/svm.hpp"
#include "terramap/mapping/map_render.hpp"
#include "terramap/mapping/rgbd_odometry_params.hpp"
#include "terramap/pipeline/ground.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/training_set.hpp"
#include "terramap/vision/vdisparity.hpp"
#include "terramap/vision/visual_classifier.hpp"
#include "terramap/vision/visual_features.hpp"
#include "terramap/vision/visual_train_settings.hpp"

namespace terramap {
namespace {

template <class P>
std::vector<SettingInfo> described(const Settings<P>& t) {
  return std::vector<SettingInfo>(t.begin(), t.end());
}

template <class P>
void expectOwnTable() {
  testing::expectBoundToTheirFields(P::settings(), described(P::settings()), P{});
}

TEST(PartSettings, GeometryPartsAreBoundToTheirFields) {
  expectOwnTable<ColumnGridParams>();
  expectOwnTable<GroundFeatureParams>();
  expectOwnTable<SmrfParams>();
  expectOwnTable<TinDensifyParams>();
  expectOwnTable<TinLabelParams>();
}

TEST(PartSettings, LearningPartsAreBoundToTheirFields) {
  expectOwnTable<SvmParams>();
  expectOwnTable<FuzzySvmParams>();
  expectOwnTable<FeatureSelectionParams>();
  expectOwnTable<MeanShiftParams>();
}

TEST(PartSettings, VisionAndMappingPartsAreBoundToTheirFields) {
  expectOwnTable<MaskRefineParams>();
  expectOwnTable<VisualFeatureParams>();
  expectOwnTable<DenseClassifierParams>();
  expectOwnTable<TerrainSamplingParams>();
  expectOwnTable<VDisparityParams>();
  expectOwnTable<MapRenderParams>();
  expectOwnTable<RgbdOdometryParams>();  // every field, each a flag of rgbd-map
  // The two whose descriptions the executable shows without OpenCV: bound to those.
  testing::expectBoundToTheirFields(VisualTrainParams::settings(), visualTrainSettingInfo(), VisualTrainParams{});
  testing::expectBoundToTheirFields(TrainingSetParams::settings(), trainingSetSettingInfo(), TrainingSetParams{});
}

// A holder's setting is its part's: one range, reached through the part.
TEST(PartSettings, HoldersTakeTheirPartsDescriptions) {
  const auto range_of = [](const auto& table, const char* key) { return setting::findInfo(table, key).range.text(); };
  const auto& g = GroundParams::settings();
  EXPECT_EQ(range_of(g, "column_size"), range_of(ColumnGridParams::settings(), "cell_size"));
  EXPECT_EQ(range_of(g, "ray_max_length"), range_of(GroundFeatureParams::settings(), "ray_max_length"));
  EXPECT_EQ(range_of(g, "densify_max_angle"), range_of(TinDensifyParams::settings(), "max_angle"));
  EXPECT_EQ(range_of(g, "smrf_slope"), range_of(SmrfParams::settings(), "slope"));
  const auto& s = selfSupSettingInfo();
  EXPECT_EQ(range_of(s, "t1"), range_of(TinLabelParams::settings(), "t1"));
  EXPECT_EQ(range_of(s, "max_train"), range_of(VisualTrainParams::settings(), "max_train_samples"));
  EXPECT_EQ(range_of(s, "min_purity"), range_of(TrainingSetParams::settings(), "min_purity"));
  // ... and writes the part's field.
  GroundParams gp;
  findSetting(g, "column_size")->set(gp, 0.25);
  EXPECT_EQ(gp.grid.cell_size, 0.25);
  SelfSupParams sp;
  findSetting(selfSupSettings(), "max_train")->set(sp, int64_t(777));
  EXPECT_EQ(sp.visual.max_train_samples, 777u);
  findSetting(selfSupSettings(), "t2")->set(sp, 0.05);
  EXPECT_EQ(sp.training.tin.t2, 0.05);
}

TEST(PartSettings, MessagesNameThePartAndTheSetting) {
  MeanShiftParams m;
  m.bandwidth = 0;
  try {
    m.validate();
    FAIL() << "bandwidth 0 taken";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "mean shift: bandwidth must be > 0, got 0") << e.what();
  }
  VDisparityParams v;
  v.max_depth_m = v.min_depth_m;  // each in its range; together not
  EXPECT_THROW(v.validate(), Error);
  MaskRefineParams r;
  r.decision_smoothing = 4;  // in [1, 1023], but even
  EXPECT_THROW(r.validate(), Error);
}

TEST(PartSettings, AnArrayOfIntegersTakesWholeNumbersOnly) {
  const auto& haar = *findSetting(VisualFeatureParams::settings(), "haar_sizes");
  VisualFeatureParams p;
  EXPECT_EQ(haar.get(p), SettingValue(std::vector<double>{3, 7, 11}));
  haar.set(p, std::vector<double>{5, 9, 13});
  EXPECT_EQ(p.haar_sizes[2], 13);
  EXPECT_THROW(haar.set(p, std::vector<double>{5, 9.5, 13}), Error);
  EXPECT_THROW(haar.set(p, std::vector<double>{5, 9}), Error);
  EXPECT_EQ(parseSettingFlag(haar, "3,7,11"), haar.get(VisualFeatureParams{}));
  const auto& colour = *findSetting(MapRenderParams::settings(), "path_bgr");
  MapRenderParams m;
  EXPECT_THROW(colour.set(m, std::vector<double>{0, 256, 0}), Error);  // beyond uint8_t
  EXPECT_THROW(colour.set(m, std::vector<double>{0, -1, 0}), Error);
}

}  // namespace
}  // namespace terramap
