// OnlineLearner (Zhou et al. 2012 §7): the streaming API on simulated forest frames.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/online.hpp"
#include "terramap/pipeline/online_settings.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"
#include "terramap/sim/forest.hpp"
#include "terramap/vision/scan_labels.hpp"
#include "settings_check.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

/// Smaller boosting / cross-validation subsets than the defaults: the test is about the loop.
OnlineParams quick() {
  OnlineParams p;
  p.selfsup.visual.selection.max_samples = 600;
  p.selfsup.visual.cv_max_samples = 600;
  return p;
}

GroundModel vehicleModel() {
  return GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model"));
}

struct Traverse {
  std::unique_ptr<sim::ForestSimulator> sim;
  std::vector<sim::ForestFrame> frames;
  Traverse() {
    sim::ForestParams p;
    p.seed = 1;
    p.image_width = 320;  // small frames keep the test fast (under ASan too)
    p.image_height = 240;
    p.fx = p.fy = 210;
    sim = std::make_unique<sim::ForestSimulator>(p, 3);
    for (int k = 0; k < 3; ++k) frames.push_back(sim->frame(k));
  }
};

const Traverse& traverse() {
  static Traverse t;
  return t;
}

double accuracy(const cv::Mat& mask, const cv::Mat& truth) {
  size_t ok = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int g = truth.at<uint8_t>(y, x);
      ok += ((g == sim::kSoil || g == sim::kGrass) == (mask.at<uint8_t>(y, x) != 0));
    }
  return double(ok) / double(mask.total());
}

TEST(OnlineLearner, FirstFrameNeedsAScanThenTrainsFromTheLidar) {
  const Traverse& t = traverse();
  OnlineParams p = quick();
  p.compare_fixed = true;
  p.lidar_labels = false;  // scans are then wanted only when a training is due
  p.refresh_drop = 0;
  p.guard = false;
  OnlineLearner L(vehicleModel(), t.sim->camera(), p);
  EXPECT_FALSE(L.trained());
  EXPECT_TRUE(L.wantsScan());
  EXPECT_THROW(L.model(), Error);
  EXPECT_THROW(L.retrain(), Error);
  const OnlineStepResult none = L.step(t.frames[0].image);
  EXPECT_EQ(none.status, Status::kFailed);
  EXPECT_NE(none.message.find("needs a LIDAR scan"), std::string::npos);
  EXPECT_FALSE(L.trained());

  const OnlineStepResult r0 = L.step(t.frames[0].image, &t.frames[0].scan);
  ASSERT_EQ(r0.status, Status::kOk) << r0.message;
  EXPECT_TRUE(L.trained());
  EXPECT_FALSE(L.wantsScan());  // the next scan is due lidar_every frames on
  EXPECT_TRUE(r0.lidar_trained);
  EXPECT_EQ(r0.trigger, "lidar");
  ASSERT_TRUE(r0.selfsup);
  EXPECT_EQ(r0.frame, 1u);  // the failed call counted as a frame
  EXPECT_EQ(r0.mask.size(), t.frames[0].image.size());
  EXPECT_EQ(r0.mask.type(), CV_8UC1);
  EXPECT_GT(accuracy(r0.mask, t.frames[0].truth), 0.9);
  // §7.1.3: thresholds are the first frame's rates + the margin.
  EXPECT_DOUBLE_EQ(r0.t_afp, r0.eval.eafp + p.margin);
  EXPECT_DOUBLE_EQ(r0.t_afn, r0.eval.eafn + p.margin);
  EXPECT_DOUBLE_EQ(r0.t_af, r0.eval.eaf + p.margin);
  // The database mirrors the first SVM's training: class-balanced (selfsup's balance_classes).
  EXPECT_EQ(r0.training_size, L.trainingSize());
  EXPECT_LE(r0.training_size, p.database.capacity);
  EXPECT_EQ(r0.training_size,
            2 * std::min({r0.selfsup->training.ground, r0.selfsup->training.non_ground, p.database.capacity / 2}));
  EXPECT_EQ(L.model().selected, L.firstModel().selected);

  const OnlineStepResult r1 = L.step(t.frames[1].image);
  ASSERT_EQ(r1.status, Status::kOk);
  EXPECT_FALSE(r1.lidar_trained);
  EXPECT_EQ(r1.fixed_mask.size(), r1.mask.size());
  EXPECT_GT(accuracy(r1.mask, t.frames[1].truth), 0.8);
  EXPECT_EQ(L.model().selected, L.firstModel().selected);  // features kept after frame 0

  cv::Mat small;
  cv::resize(t.frames[1].image, small, cv::Size(160, 120));
  EXPECT_THROW(L.step(small), Error);
  CameraModel other = t.sim->camera();
  other.width = 160;
  other.height = 120;
  EXPECT_THROW(L.step(t.frames[1].image, nullptr, &other), Error);
}

/// Frame 0 with a 40x16 patch of its sky pasted where the first mask has ground 20 px around.
cv::Mat withHole(const cv::Mat& image, const cv::Mat& mask, cv::Rect& patch) {
  cv::Mat inner;
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(81, 41)), cv::Point(-1, -1), 1,
            cv::BORDER_CONSTANT, cv::Scalar(0));  // the image border is no ground
  std::vector<cv::Point> at;
  cv::findNonZero(inner, at);
  if (at.empty()) return cv::Mat();
  const cv::Point c = at[at.size() / 2];
  patch = cv::Rect(c.x - 20, c.y - 8, 40, 16);
  cv::Mat img = image.clone();
  image(cv::Rect(c.x - 20, 0, 40, 16)).copyTo(img(patch));
  return img;
}

TEST(OnlineLearner, AHoleInTheGroundTriggersARetrainingOnItsPixels) {
  const Traverse& t = traverse();
  OnlineParams p = quick();
  p.guard = false;  // the paper's mechanism alone (the guard is tested below)
  p.lidar_labels = false;  // the classifier's own mask (where the patch goes)
  OnlineLearner L(vehicleModel(), t.sim->camera(), p);
  const OnlineStepResult r0 = L.step(t.frames[0].image, &t.frames[0].scan);
  ASSERT_EQ(r0.status, Status::kOk);
  // The classifier calls the sky patch non-ground, the morphology fills the hole (EAFP), and its
  // pixels become ground candidates.
  cv::Rect patch;
  const cv::Mat img = withHole(t.frames[0].image, r0.mask, patch);
  ASSERT_FALSE(img.empty()) << "no ground 20 px around a patch";
  const size_t before = L.trainingSize();
  const OnlineStepResult r = L.step(img);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_GT(r.eval.eafp, r.t_afp);
  EXPECT_TRUE(r.retrained);
  EXPECT_EQ(r.trigger, "EAFP");
  EXPECT_GT(r.update.added, 0u);
  EXPECT_LE(r.update.added, p.database.max_new);
  // Bounded: rows beyond the capacity leave, as many as came in too many.
  EXPECT_EQ(r.training_size, std::min(p.database.capacity, before + r.update.added));
  EXPECT_EQ(r.update.removed, before + r.update.added - r.training_size);
  EXPECT_EQ(L.retrainings(), 1u);
  // Reclassified with the new classifier: the candidates' decision values moved towards ground.
  double before_sum = 0, after_sum = 0;
  size_t inside = 0;
  for (const SelfEvalCandidate& c : r.eval.candidates) {
    if (!patch.contains({c.u, c.v})) continue;
    EXPECT_GT(c.label, 0);
    ++inside;
    before_sum += c.decision;
    after_sum += r.decision.at<float>(c.v, c.u);
  }
  EXPECT_GT(inside, 0u);
  EXPECT_GT(after_sum, before_sum);
}

TEST(OnlineLearner, FixedNeverRetrainsAndLidarRefreshIsDue) {
  const Traverse& t = traverse();
  OnlineParams p = quick();
  p.fixed = true;
  p.lidar_labels = false;
  p.refresh_drop = 0;
  OnlineLearner F(vehicleModel(), t.sim->camera(), p);
  const OnlineStepResult f0 = F.step(t.frames[0].image, &t.frames[0].scan);
  ASSERT_EQ(f0.status, Status::kOk);
  EXPECT_FALSE(F.wantsScan());
  cv::Rect patch;
  const cv::Mat img = withHole(t.frames[0].image, f0.mask, patch);
  ASSERT_FALSE(img.empty());
  const OnlineStepResult r = F.step(img);
  EXPECT_FALSE(r.retrained);
  EXPECT_EQ(F.retrainings(), 0u);

  OnlineParams q = quick();
  q.lidar_every = 2;
  q.lidar_labels = false;
  q.refresh_drop = 0;
  q.guard = false;  // the guard too judges by the frame's scan
  OnlineLearner L(vehicleModel(), t.sim->camera(), q);
  ASSERT_EQ(L.step(t.frames[0].image, &t.frames[0].scan).status, Status::kOk);
  EXPECT_FALSE(L.wantsScan());
  EXPECT_EQ(L.step(t.frames[1].image).status, Status::kOk);
  EXPECT_TRUE(L.wantsScan());
  const OnlineStepResult r2 = L.step(t.frames[2].image, &t.frames[2].scan);
  ASSERT_EQ(r2.status, Status::kOk);
  EXPECT_TRUE(r2.lidar_trained) << r2.message;
  EXPECT_EQ(r2.trigger, "lidar");
  EXPECT_FALSE(L.wantsScan());
  EXPECT_GT(accuracy(r2.mask, t.frames[2].truth), 0.8);
}

TEST(OnlineLearner, GuardKeepsARetrainingOnlyWhenTheSelfEvaluationDoesNotGetWorse) {
  // The sky patch on the ground triggers a retraining (EAFP). Without a scan the guard compares
  // the frame's EAF before and after it: a retraining kept leaves the frame's EAF no larger; one
  // undone puts the database and the classifier back as they were, and the frame keeps the
  // classification made before it. Both patch sides of the frame are tried, so that the test
  // does not hang on one outcome.
  const Traverse& t = traverse();
  for (int side = 0; side < 2; ++side) {
    OnlineParams p = quick();
    ASSERT_TRUE(p.guard);
    p.lidar_labels = false;  // the classifier's own mask (where the patch goes)
    OnlineLearner L(vehicleModel(), t.sim->camera(), p);
    const OnlineStepResult r0 = L.step(t.frames[0].image, &t.frames[0].scan);
    ASSERT_EQ(r0.status, Status::kOk);
    cv::Mat mask0 = r0.mask.clone();
    if (side == 1) mask0(cv::Rect(0, 0, mask0.cols / 2, mask0.rows)).setTo(0);  // the patch on the right
    cv::Rect patch;
    const cv::Mat img = withHole(t.frames[0].image, mask0, patch);
    ASSERT_FALSE(img.empty());
    const size_t before = L.trainingSize();
    const size_t svs = L.model().svm.supportVectors().size();
    const OnlineStepResult r = L.step(img);
    ASSERT_EQ(r.status, Status::kOk);
    ASSERT_EQ(r.trigger, "EAFP") << side;
    ASSERT_GT(r.update.added, 0u);
    ASSERT_NE(r.rejected, r.retrained) << side;  // tried: either kept or undone
    if (r.retrained) {
      cv::Mat morph;
      EXPECT_LE(selfEvaluate(r.decision, L.evalParams(), morph).eaf, r.eval.eaf + 1e-12) << side;
      EXPECT_EQ(L.retrainings(), 1u);
      EXPECT_EQ(L.rejections(), 0u);
    } else {
      EXPECT_EQ(L.retrainings(), 0u);
      EXPECT_EQ(L.rejections(), 1u);
      EXPECT_EQ(L.trainingSize(), before);
      EXPECT_EQ(L.model().svm.supportVectors().size(), svs);
      for (const SelfEvalCandidate& c : r.eval.candidates) ASSERT_EQ(r.decision.at<float>(c.v, c.u), c.decision);
    }
  }
}

TEST(OnlineLearner, LidarLabelsOverrideTheMaskWhereTheScanHits) {
  const Traverse& t = traverse();
  OnlineParams p = quick();
  p.lidar_label_radius = 1;
  OnlineLearner L(vehicleModel(), t.sim->camera(), p);
  ASSERT_EQ(L.step(t.frames[0].image, &t.frames[0].scan).status, Status::kOk);
  EXPECT_TRUE(L.wantsScan());  // every frame, for its labels
  const OnlineStepResult r = L.step(t.frames[1].image, &t.frames[1].scan);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_FALSE(r.lidar_trained);
  EXPECT_GE(r.lidar_agreement, 0.0);
  EXPECT_LE(r.lidar_agreement, 1.0);
  // The labels the learner paints: eq. (16) with T1 = lidar_label_t1 on the frame's scan (here
  // the whole scan: the learner's in-view crop keeps these points), no purity test, the occlusion
  // test over the purity radius, by obstacle points only for ground points.
  const SelfSupParams used = scaledSelfSupParams(p.selfsup, t.frames[1].image.cols);
  const GroundResult g = runGround(t.frames[1].scan, selfSupGroundModel(vehicleModel(), used));
  ASSERT_EQ(g.status, Status::kOk);
  const TrainingSetParams tp = scanLabelParams(used.training, p.lidar_label_t1);
  EXPECT_EQ(tp.tin.t1, 0.15);
  EXPECT_EQ(tp.tin.t2, used.training.tin.t2);
  EXPECT_EQ(tp.min_purity, 0.0);
  EXPECT_EQ(tp.occlusion_radius, used.training.purity_radius);
  EXPECT_TRUE(tp.ground_occluded_by_obstacles_only);
  const TrainingSetResult ts = makeTrainingSet(t.frames[1].scan, g.height, t.sim->camera(), tp);
  ASSERT_EQ(ts.status, Status::kOk);
  // Painted: the labelled pixels, widened along rows and bridged along columns.
  EXPECT_GT(r.lidar_pixels, ts.pixels.size() / 2);
  size_t non_ground = 0, ground = 0, ground_kept = 0;
  for (const TrainingPixel& px : ts.pixels)
    if (px.label < 0) {
      ++non_ground;
      ASSERT_EQ(r.mask.at<uint8_t>(px.v, px.u), 0) << px.u << "," << px.v;  // an obstacle point always wins
    } else {
      ++ground;
      ground_kept += r.mask.at<uint8_t>(px.v, px.u) == 255 ? 1 : 0;
    }
  EXPECT_GT(non_ground, 0u);
  ASSERT_GT(ground, 100u);
  // Ground points are ground, but where an obstacle gap of a column is bridged over them.
  EXPECT_GT(double(ground_kept) / double(ground), 0.9);
  // Off: the classifier's mask alone (the same classifier and frame).
  OnlineParams q = p;
  q.lidar_labels = false;
  OnlineLearner M(vehicleModel(), t.sim->camera(), q);
  ASSERT_EQ(M.step(t.frames[0].image, &t.frames[0].scan).status, Status::kOk);
  const OnlineStepResult m = M.step(t.frames[1].image, &t.frames[1].scan);
  ASSERT_EQ(m.status, Status::kOk);
  EXPECT_EQ(m.lidar_pixels, 0u);
  EXPECT_GT(cv::countNonZero(m.mask != r.mask), 0);
}

TEST(OnlineLearner, AReselectingRefreshIsAFreshSelfSupervisedRun) {
  // A refresh runs the whole chain on its frame: its mask, features and horizon are those of
  // runSelfSupervised on the same scan and image (with the refresh's boosting / CV subsets).
  const Traverse& t = traverse();
  OnlineParams p = quick();
  p.lidar_every = 2;
  p.lidar_labels = false;
  ASSERT_EQ(p.refresh, OnlineRefresh::kReselect);
  OnlineLearner L(vehicleModel(), t.sim->camera(), p);
  ASSERT_EQ(L.step(t.frames[0].image, &t.frames[0].scan).status, Status::kOk);
  ASSERT_EQ(L.step(t.frames[1].image).status, Status::kOk);
  const OnlineStepResult r2 = L.step(t.frames[2].image, &t.frames[2].scan);
  ASSERT_EQ(r2.status, Status::kOk);
  ASSERT_TRUE(r2.lidar_trained) << r2.message;
  ASSERT_TRUE(r2.selfsup);
  SelfSupParams sp = p.selfsup;
  sp.visual.selection.max_samples = std::min(sp.visual.selection.max_samples, p.refresh_samples);
  sp.visual.cv_max_samples = std::min(sp.visual.cv_max_samples, p.refresh_samples);
  const SelfSupResult fresh = runSelfSupervised(t.frames[2].scan, vehicleModel(), t.sim->camera(), t.frames[2].image, sp);
  ASSERT_EQ(fresh.status, Status::kOk);
  EXPECT_EQ(L.model().selected, fresh.model.selected);
  EXPECT_EQ(cv::countNonZero(r2.mask != fresh.mask), 0);
  EXPECT_EQ(L.evalParams().morphology.use_horizon, fresh.have_horizon);
  EXPECT_EQ(r2.training_size, L.trainingSize());
}

TEST(OnlineParams, SettingsTableHasTheStructsDefaultsAndReachesEachField) {
  // The executable's flags (their defaults shown without OnlineParams, no OpenCV there), params.yaml
  // and the future Python keyword arguments come from this one table.
  testing::expectBoundToTheirFields(onlineSettings(), onlineSettingInfo(), OnlineParams{});
  // Its parts' own tables, which their validate() reads.
  testing::expectBoundToTheirFields(selfEvalSettings(), selfEvalSettingInfo(), SelfEvalParams{});
  testing::expectBoundToTheirFields(trainingDatabaseSettings(), trainingDatabaseSettingInfo(), TrainingDatabaseParams{});
  // The paper's configuration differs from terramap's in the settings it names, not elsewhere.
  const OnlineParams def, paper = OnlineParams::paper();
  std::vector<std::string> differ;
  for (const auto& s : onlineSettings())
    if (s.get(def) != s.get(paper)) differ.push_back(s.key);
  EXPECT_EQ(differ, (std::vector<std::string>{"candidates", "refresh", "refresh_drop", "lidar_labels", "guard"}));
}

TEST(OnlineParams, PaperConfiguration) {
  const OnlineParams p = OnlineParams::paper();
  EXPECT_NO_THROW(p.validate());
  EXPECT_EQ(p.lidar_every, 0);
  EXPECT_TRUE(p.eval.island_candidates);
  EXPECT_FALSE(p.lidar_labels);
  EXPECT_FALSE(p.guard);
  EXPECT_EQ(p.refresh, OnlineRefresh::kKeepFeatures);
  EXPECT_FALSE(p.selfsup.visual.texture);
  OnlineParams q;
  q.refresh_samples = 10;
  EXPECT_THROW(q.validate(), Error);
  q = OnlineParams{};
  q.lidar_label_radius = 65;
  EXPECT_THROW(q.validate(), Error);
  q = OnlineParams{};
  q.lidar_label_t1 = 0;
  EXPECT_THROW(q.validate(), Error);
}

TEST(OnlineParams, Validate) {
  OnlineParams p;
  EXPECT_NO_THROW(p.validate());
  p.margin = -0.1;
  EXPECT_THROW(p.validate(), Error);
  p = OnlineParams{};
  p.lidar_every = -1;
  EXPECT_THROW(p.validate(), Error);
  p = OnlineParams{};
  p.database.max_new = 0;
  EXPECT_THROW(p.validate(), Error);
}

}  // namespace
}  // namespace terramap
