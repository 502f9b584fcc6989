// Tests of the ground pipeline: model file round trip and rejection, training and labelling a
// synthetic scene, GroundEstimator buffer reuse, failure statuses, the column analysis, and the
// shipped vehicle model on a real RELLIS-3D scan (skipped when absent).
#include "terramap/pipeline/ground.hpp"
#include "terramap/pipeline/ground_train.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---- synthetic scene ----------------------------------------------------------------------

struct Scene {
  Scan scan;
  std::vector<uint32_t> truth;  // 1 ground, 0 non-ground, 2 invalid (ignored)
};

float groundZ(float x, float y) { return 0.04f * x - 0.03f * y; }

/// A tilted plane of ground points (0.1 m spacing over 20 x 20 m, jittered, 1 cm noise), boxes
/// and poles 0.5 - 3 m tall standing on it (no ground under their footprint), a few NaN and
/// (0,0,0) points. The sensor is at (0, 0, 1.7), 1.7 m above the plane.
Scene makeScene(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jit(-0.03f, 0.03f), noise(-0.01f, 0.01f), u(0.f, 1.f);
  struct Box {
    float x0, y0, x1, y1, h;
  };
  std::vector<Box> boxes;
  while (boxes.size() < 10) {
    const bool pole = boxes.size() >= 6;
    const float cx = -8.f + 16.f * u(rng), cy = -8.f + 16.f * u(rng);
    if (std::hypot(cx, cy) < 3.f) continue;
    const float half = pole ? 0.1f : 0.4f + 0.6f * u(rng);
    const float h = pole ? 2.5f + 0.5f * u(rng) : 0.5f + 2.5f * u(rng);
    boxes.push_back({cx - half, cy - half, cx + half, cy + half, h});
  }
  auto inBox = [&](float x, float y) {
    for (const Box& b : boxes)
      if (x >= b.x0 - 0.05f && x <= b.x1 + 0.05f && y >= b.y0 - 0.05f && y <= b.y1 + 0.05f) return true;
    return false;
  };
  Scene s;
  auto add = [&](float x, float y, float z, uint32_t t) {
    s.scan.points.push_back({x, y, z, u(rng)});
    s.truth.push_back(t);
  };
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      const float x = -10.f + 0.1f * float(i) + 0.05f + jit(rng), y = -10.f + 0.1f * float(j) + 0.05f + jit(rng);
      if (inBox(x, y)) continue;
      add(x, y, groundZ(x, y) + noise(rng), 1);
    }
  for (const Box& b : boxes) {
    const float g = groundZ(0.5f * (b.x0 + b.x1), 0.5f * (b.y0 + b.y1));
    // Top.
    for (float x = b.x0; x <= b.x1 + 1e-4f; x += 0.1f)
      for (float y = b.y0; y <= b.y1 + 1e-4f; y += 0.1f) add(x + jit(rng), y + jit(rng), g + b.h + noise(rng), 0);
    // Sides, from 0.1 m above the ground up to the top.
    for (float z = g + 0.1f; z < g + b.h; z += 0.1f) {
      for (float x = b.x0; x <= b.x1 + 1e-4f; x += 0.1f) {
        add(x, b.y0, z, 0);
        add(x, b.y1, z, 0);
      }
      for (float y = b.y0 + 0.1f; y < b.y1 - 1e-4f; y += 0.1f) {
        add(b.x0, y, z, 0);
        add(b.x1, y, z, 0);
      }
    }
  }
  // Invalid returns, spread through the scan.
  for (int k = 0; k < 40; ++k) {
    const size_t at = size_t(u(rng) * float(s.scan.size()));
    s.scan.points.insert(s.scan.points.begin() + long(at), k % 2 ? Point{kNaN, kNaN, kNaN, 0.f} : Point{});
    s.truth.insert(s.truth.begin() + long(at), 2u);
  }
  return s;
}

GroundParams sceneParams() {
  GroundParams p;
  p.features.sensor_origin = Eigen::Vector3f(0.f, 0.f, 1.7f);
  return p;
}

/// A model trained on the scene of `seed` (linear SVM, paper C = 100).
GroundModel trainOn(uint32_t seed) {
  const Scene s = makeScene(seed);
  GroundModel m;
  m.name = "synthetic";
  m.params = sceneParams();
  GroundSamples S;
  appendGroundSamples(s.scan, s.truth, m.params, S);
  EXPECT_EQ(S.dims, 8);
  m.svm.train(S.X, S.y, S.dims, SvmParams{});
  return m;
}

const GroundModel& syntheticModel() {
  static const GroundModel m = trainOn(1);
  return m;
}

/// A small trained model with non-default everything, for the file tests.
GroundModel oddModel() {
  GroundModel m;
  m.name = "roundtrip";
  m.trained_on = "scan_a.bin scan_b.bin";
  m.cv_accuracy = 0.875;
  GroundParams& p = m.params;
  p.grid.cell_size = 0.4;
  p.features.voxel_size = 0.6;
  p.features.pyramid_levels = 3;
  p.features.ray_model = GroundFeatureParams::RayModel::kVertical;
  p.features.sensor_origin = Eigen::Vector3f(1.5f, -2.25f, 1.7f);
  p.features.rays_to_all_points = true;
  p.features.setEnabled({"f1", "f2", "f3", "f5", "f7"});
  p.ground_above = 0.25;
  p.ground_below = 0.7;
  p.hull_max_dist = 3.5;
  p.decision_threshold = -0.125;
  p.seed_radius = 1.5;
  p.seed_max_slope = 25;
  p.seed_tolerance = 0.3;
  p.structure_low = 0.4;
  p.structure_high = 1.8;
  p.structure_ground_above = 0.1;
  p.low_outlier_radius = 3.0;
  p.low_outlier_depth = 0.8;
  p.densify_cell = 25.0;
  p.densify_max_dist = 1.25;
  p.densify_max_angle = 12.0;
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.f, 1.f);
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int k = 0; k < 200; ++k) {
    float s = 0;
    for (int d = 0; d < 5; ++d) {
      const float v = n(rng) * float(d + 1) + float(10 * d);
      X.push_back(v);
      s += (v - float(10 * d)) / float(d + 1) * (d % 2 ? 1.f : -0.5f);
    }
    y.push_back(s > 0 ? 1 : -1);
  }
  m.svm.train(X, y, 5, SvmParams{});
  return m;
}

template <typename Fn>
std::string errorOf(Fn fn) {
  try {
    fn();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected terramap::Error, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected terramap::Error, nothing thrown";
  return {};
}

std::string replaceLine(const std::string& text, const std::string& prefix, const std::string& line) {
  const size_t at = text.find("\n" + prefix);
  EXPECT_NE(at, std::string::npos) << prefix;
  const size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + line + text.substr(end);
}

// ---- model file -------------------------------------------------------------------------

TEST(GroundModelFile, RoundTripKeepsEverything) {
  const GroundModel m = oddModel();
  const std::string text = m.serialize();
  EXPECT_EQ(text.rfind("terramap-ground-model 1\n", 0), 0u);
  const GroundModel r = GroundModel::deserialize(text);
  EXPECT_EQ(r.name, m.name);
  EXPECT_EQ(r.trained_on, m.trained_on);
  EXPECT_EQ(r.cv_accuracy, m.cv_accuracy);
  const GroundParams &a = m.params, &b = r.params;
  EXPECT_EQ(b.grid.cell_size, a.grid.cell_size);
  EXPECT_EQ(b.grid.max_cells, a.grid.max_cells);
  EXPECT_EQ(b.features.voxel_size, a.features.voxel_size);
  EXPECT_EQ(b.features.pyramid_levels, a.features.pyramid_levels);
  EXPECT_EQ(b.features.ray_model, a.features.ray_model);
  EXPECT_EQ(b.features.sensor_origin, a.features.sensor_origin);
  EXPECT_EQ(b.features.rays_to_all_points, a.features.rays_to_all_points);
  EXPECT_EQ(b.features.enabled, a.features.enabled);
  for (const auto& s : GroundParams::settings()) {
    if (s.in_model) {
      EXPECT_EQ(s.get(a), s.get(b)) << s.key;
    }
  }
  EXPECT_EQ(b.low_outlier_radius, 3.0);
  EXPECT_EQ(b.densify_max_angle, 12.0);
  EXPECT_EQ(r.svm.dims(), 5);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-20.f, 60.f);
  for (int k = 0; k < 100; ++k) {
    float row[5];
    for (float& v : row) v = u(rng);
    EXPECT_EQ(r.svm.decision(row), m.svm.decision(row));
  }
  EXPECT_EQ(r.serialize(), text);
}

TEST(GroundModelFile, RoundTripNameWithSpaces) {
  GroundModel m = oddModel();
  m.name = "vehicle v2 (kitti)";
  // Regression (fixed): ground.cpp serialize() writes "name <name>" but deserialize() reads one word, so a
  // model name with spaces (ground-train --name "a b") comes back as its first word.
  EXPECT_EQ(GroundModel::deserialize(m.serialize()).name, m.name);
}

TEST(GroundModelFile, ShippedVehicleModelLoads) {
  const GroundModel m = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  EXPECT_EQ(m.name, "vehicle");
  EXPECT_EQ(m.svm.dims(), m.params.features.numEnabled());
  EXPECT_NO_THROW(GroundEstimator{m});
}

TEST(GroundModelFile, RayMaxLengthKeyDefaultAndValidation) {
  // The f8 ray cap is a scalar key: written, read back, validated; a model file without it
  // (every model written before it existed) loads with the default 120 m.
  GroundModel m = oddModel();
  m.params.features.ray_max_length = 42.5;
  const std::string text = m.serialize();
  EXPECT_NE(text.find("\nray_max_length 42.5\n"), std::string::npos);
  EXPECT_EQ(GroundModel::deserialize(text).params.features.ray_max_length, 42.5);
  const std::string without = replaceLine(text, "ray_max_length ", "# (no ray cap key)");
  EXPECT_EQ(GroundModel::deserialize(without).params.features.ray_max_length, 120.0);
  EXPECT_EQ(GroundModel::deserialize(replaceLine(text, "ray_max_length ", "ray_max_length 0")).params.features.ray_max_length, 0.0);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(replaceLine(text, "ray_max_length ", "ray_max_length 0.5")); })
                .find("ray_max_length must be 0 or in [1, 100000] m, got 0.5"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(replaceLine(text, "ray_max_length ", "ray_max_length -3")); })
                .find("ray_max_length"),
            std::string::npos);
  GroundParams p;
  p.features.ray_max_length = 2e5;
  EXPECT_THROW(p.validate(), Error);
  EXPECT_NE(findSetting(GroundParams::settings(), "ray_max_length"), nullptr);
  // The shipped models carry no such key: they load with the default.
  for (const char* name : {"vehicle", "airborne"})
    EXPECT_EQ(GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR "/data/models/") + name + ".model"))
                  .params.features.ray_max_length,
              120.0)
        << name;
}

TEST(GroundEstimator, MergedScansFarApartKeepTheSensorScanLabels) {
  // A KITTI scan and a copy 200 m away in x, one cloud, the vehicle model: the ray cap keeps
  // the copy's rays off the scan's columns, so the scan's columns get the same seeds as the
  // scan alone (features f1..f8 equal); labels agree away from the scan's hull edge.
  const std::string path = TERRAMAP_SHARED_DATA "/kitti_odometry_00/velodyne/000000.bin";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const Scan scan = io::readScan(path);
  Scan merged = scan;
  for (Point p : scan.points) {
    if (!isInvalid(p)) p.x += 200.f;
    merged.points.push_back(p);
  }
  const GroundModel m = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  GroundEstimator est(m);
  const GroundResult alone = est.run(scan);
  const size_t seeds_alone = alone.seeds;
  // Features of the scan's columns, alone and merged.
  ColumnGrid ga, gm;
  ga.build(scan, m.params.grid);
  gm.build(merged, m.params.grid);
  GroundFeatureMatrix fa, fm;
  computeGroundFeatures(scan, ga, m.params.features, fa);
  computeGroundFeatures(merged, gm, m.params.features, fm);
  std::map<int32_t, std::vector<float>> by_min;  // scan point index of the minimum -> row
  for (size_t r = 0; r < fm.rows(); ++r)
    if (gm.minima()[r] < int32_t(scan.size())) by_min[gm.minima()[r]] = std::vector<float>(fm.row(r), fm.row(r) + fm.dims);
  ASSERT_EQ(by_min.size(), fa.rows());
  for (size_t r = 0; r < fa.rows(); ++r)
    ASSERT_EQ(by_min.at(ga.minima()[r]), std::vector<float>(fa.row(r), fa.row(r) + fa.dims)) << "column " << r;
  const GroundResult both = est.run(merged);
  ASSERT_EQ(both.status, Status::kOk);
  EXPECT_GT(both.seeds, seeds_alone);
  size_t agree = 0, judged = 0;
  for (size_t k = 0; k < scan.size(); ++k) {
    if (alone.labels[k] == kUnclassified) continue;
    ++judged;
    agree += both.labels[k] == alone.labels[k];
  }
  EXPECT_GT(double(agree), 0.99 * double(judged));
}

TEST(GroundModelFile, DeserializeRejects) {
  const std::string good = oddModel().serialize();
  ASSERT_NO_THROW(GroundModel::deserialize(good));

  EXPECT_NE(errorOf([&] { GroundModel::deserialize("terramap-gruond-model 1\n" + good.substr(good.find('\n') + 1)); })
                .find("not a terramap ground model"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(""); }).find("not a terramap ground model"), std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize("hello world\n"); }).find("not a terramap ground model"),
            std::string::npos);

  const std::string v99 = "terramap-ground-model 99\n" + good.substr(good.find('\n') + 1);
  const std::string vmsg = errorOf([&] { GroundModel::deserialize(v99); });
  EXPECT_NE(vmsg.find("format version"), std::string::npos) << vmsg;
  EXPECT_NE(vmsg.find("99"), std::string::npos) << vmsg;
  EXPECT_NE(errorOf([&] { GroundModel::deserialize("terramap-ground-model\n"); }).find("version"), std::string::npos);

  const std::string unknown = replaceLine(good, "name ", "name roundtrip\nbogus_key 3");
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(unknown); }).find("bogus_key"), std::string::npos);

  const std::string no_svm = good.substr(0, good.find("\nsvm\n") + 1);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(no_svm); }).find("svm"), std::string::npos);

  const std::string fewer = replaceLine(good, "features ", "features f1 f2");
  const std::string fmsg = errorOf([&] { GroundModel::deserialize(fewer); });
  EXPECT_NE(fmsg.find("features"), std::string::npos) << fmsg;
  EXPECT_NE(fmsg.find('5'), std::string::npos) << fmsg;

  const std::string nofeat = replaceLine(good, "features ", "# no features");
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(nofeat); }).find("features"), std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(replaceLine(good, "features ", "features f1 f2 f3 f5 f9")); })
                .find("f9"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(replaceLine(good, "ground_above ", "ground_above abc")); })
                .find("ground_above"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { GroundModel::deserialize(replaceLine(good, "ground_above ", "ground_above 50")); })
                .find("ground_above"),
            std::string::npos);
  errorOf([&] { GroundModel::deserialize(replaceLine(good, "ray_model ", "ray_model sideways")); });
  errorOf([&] { GroundModel::deserialize(replaceLine(good, "column_size ", "column_size 0")); });
  errorOf([&] { GroundModel::deserialize(replaceLine(good, "sensor_origin ", "sensor_origin 1 2")); });
  // A broken svm block.
  errorOf([&] { GroundModel::deserialize(good.substr(0, good.size() - 30)); });
}

// ---- hostile model files (issue 13) ------------------------------------------------------

TEST(GroundModelHostile, TruncatedModelNeedsItsFinalNewline) {
  // Was: data/models/vehicle.model cut inside its last weight (-0.77115678000000543) loaded with
  // the weight -0.77.
  const std::string text = io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model");
  ASSERT_EQ(text.back(), '\n');
  const size_t at = text.rfind("-0.77115678");
  ASSERT_NE(at, std::string::npos);
  for (const std::string& cut : {text.substr(0, at + 5), text.substr(0, text.size() - 1), text.substr(0, at + 1)}) {
    const std::string msg = errorOf([&] { GroundModel::deserialize(cut); });
    EXPECT_NE(msg.find("does not end with a newline"), std::string::npos) << msg;
  }
  // A cut right after a line end of the svm block: the block is incomplete.
  const std::string msg = errorOf([&] { GroundModel::deserialize(text.substr(0, text.find("svm_bias"))); });
  EXPECT_NE(msg.find("SVM"), std::string::npos) << msg;
}

TEST(GroundModelHostile, ShippedModelsAndWrittenModelsLoad) {
  for (const char* f : {"vehicle", "airborne"}) {
    const std::string path = std::string(TERRAMAP_SOURCE_DIR "/data/models/") + f + ".model";
    const GroundModel m = GroundModel::deserialize(io::readTextFile(path));
    EXPECT_EQ(m.name, f);
    EXPECT_NO_THROW(GroundEstimator{m});
    // What serialize() writes ends with a newline and reads back to the same text.
    const std::string again = m.serialize();
    // The shipped file byte for byte, with the keys added since it was written (at their
    // defaults): the settings table writes the keys, their order and their numbers as the
    // hand-written writer did.
    {
      std::istringstream want(io::readTextFile(path)), got(again);
      std::string w, g;
      size_t added = 0;
      while (std::getline(want, w)) {
        while (std::getline(got, g) && g != w) {
          EXPECT_NE(findSetting(GroundParams::settings(), g.substr(0, g.find(' '))), nullptr) << f << ": " << g;
          ++added;
        }
        EXPECT_EQ(g, w) << f;
      }
      EXPECT_FALSE(std::getline(got, g)) << f << ": " << g;
      EXPECT_LE(added, 3u) << f;  // smrf_window, smrf_slope, ray_max_length
    }
    EXPECT_EQ(again.back(), '\n');
    EXPECT_EQ(GroundModel::deserialize(again).serialize(), again);
  }
}

TEST(GroundModelHostile, DuplicateKeysAreAnError) {
  // Was: the last of two lines silently won.
  const std::string good = oddModel().serialize();
  const auto expectMsg = [](const std::string& text, const std::string& needle) {
    const std::string msg = errorOf([&] { GroundModel::deserialize(text); });
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
  };
  expectMsg(replaceLine(good, "ground_above ", "ground_above 0.2\nground_above 0.3"), "duplicate key 'ground_above'");
  expectMsg(replaceLine(good, "name ", "name a\nname b"), "duplicate key 'name'");
  expectMsg(replaceLine(good, "features ", "features f1 f2 f3 f5 f7\nfeatures f1 f2 f3 f5 f7"), "duplicate key 'features'");
  expectMsg(replaceLine(good, "column_size ", "column_size 0.4\ncolumn_size 0.8"), "duplicate key 'column_size'");
  expectMsg(replaceLine(good, "svm_C ", "svm_C 100\nsvm_C 1"), "duplicate key 'svm_C'");
  expectMsg(replaceLine(good, "features ", "features f1 f2 f3 f5 f5 f7"), "features: 'f5' listed twice");
}

TEST(GroundModelHostile, NumbersAreStrictAndValuesValidated) {
  const std::string good = oddModel().serialize();
  const auto expectMsg = [](const std::string& text, const std::string& needle) {
    const std::string msg = errorOf([&] { GroundModel::deserialize(text); });
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
  };
  // Each was read by operator>> as a (different) number.
  expectMsg(replaceLine(good, "ground_above ", "ground_above 0.3abc"), "bad value for 'ground_above': '0.3abc'");
  expectMsg(replaceLine(good, "ground_above ", "ground_above 0x1"), "bad value for 'ground_above': '0x1'");
  expectMsg(replaceLine(good, "seed_radius ", "seed_radius inf"), "bad value for 'seed_radius': 'inf'");
  expectMsg(replaceLine(good, "hull_max_dist ", "hull_max_dist 1e999"), "bad value for 'hull_max_dist': '1e999'");
  expectMsg(replaceLine(good, "decision_threshold ", "decision_threshold nan"), "bad value for 'decision_threshold'");
  expectMsg(replaceLine(good, "pyramid_levels ", "pyramid_levels 4.5"), "pyramid_levels must be an integer");
  expectMsg(replaceLine(good, "pyramid_levels ", "pyramid_levels 0"), "pyramid_levels must be an integer in [1, 50]");
  expectMsg(replaceLine(good, "ground_above ", "ground_above 0.3 0.4"), "'ground_above' needs 1 value, got 2");
  expectMsg(replaceLine(good, "sensor_origin ", "sensor_origin 1 2 3 4"), "'sensor_origin' needs 3 values, got 4");
  expectMsg(replaceLine(good, "rays_to_all_points ", "rays_to_all_points 2"), "rays_to_all_points must be 0 or 1");
  expectMsg(replaceLine(good, "cv_accuracy ", "cv_accuracy 7"), "cv_accuracy must be in [0, 1]");
  expectMsg(replaceLine(good, "voxel_size ", "voxel_size -1"), "voxel_size");
  expectMsg(replaceLine(good, "svm_gamma ", "svm_gamma -1"), "svm_gamma must be > 0");
  expectMsg(replaceLine(good, "svm_C ", "svm_C 0"), "svm_C must be > 0");
  expectMsg(replaceLine(good, "svm\n", "svm extra"), "'svm' needs 0 values");
  // cv_accuracy -1 means "not run": accepted.
  EXPECT_EQ(GroundModel::deserialize(replaceLine(good, "cv_accuracy ", "cv_accuracy -1")).cv_accuracy, -1);
}

TEST(GroundModelHostile, ControlBytesInKeysStayOneCleanLine) {
  const std::string good = oddModel().serialize();
  const std::string msg = errorOf([&] { GroundModel::deserialize(replaceLine(good, "name ", "name x\ng\x02round_above 1")); });
  for (unsigned char c : msg) EXPECT_FALSE(c < 0x20 || c == 0x7f) << msg;
  EXPECT_NE(msg.find("unknown key 'g\\x02round_above'"), std::string::npos) << msg;
}

TEST(GroundParams, Validate) {
  EXPECT_NO_THROW(GroundParams{}.validate());
  for (auto mut : std::vector<void (*)(GroundParams&)>{
           [](GroundParams& p) { p.ground_above = -0.1; }, [](GroundParams& p) { p.ground_above = 11; },
           [](GroundParams& p) { p.ground_below = -1; }, [](GroundParams& p) { p.hull_max_dist = -1; },
           [](GroundParams& p) { p.decision_threshold = std::numeric_limits<double>::infinity(); },
           [](GroundParams& p) { p.seed_radius = 51; }, [](GroundParams& p) { p.seed_max_slope = 90; },
           [](GroundParams& p) { p.seed_tolerance = -1; }, [](GroundParams& p) { p.structure_high = 0.2; },
           [](GroundParams& p) { p.structure_ground_above = -0.01; },
           [](GroundParams& p) { p.grid.cell_size = 0; }, [](GroundParams& p) { p.features.voxel_size = 0; },
           [](GroundParams& p) { p.low_outlier_radius = -1; }, [](GroundParams& p) { p.low_outlier_depth = 0; },
           [](GroundParams& p) { p.densify_cell = 0.5; }, [](GroundParams& p) { p.densify_cell = 501; },
           [](GroundParams& p) { p.densify_cell = 10; p.densify_max_angle = 90; },
           [](GroundParams& p) { p.ground_above = std::numeric_limits<double>::quiet_NaN(); }}) {
    GroundParams p;
    mut(p);
    EXPECT_THROW(p.validate(), Error);
  }
}

// ---- pipeline on the synthetic scene -------------------------------------------------------

TEST(GroundPipeline, TrainedModelLabelsAnotherScene) {
  const GroundModel& model = syntheticModel();
  const Scene s = makeScene(2);
  Tin tin;
  const GroundResult r = runGround(s.scan, model, &tin);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ASSERT_EQ(r.labels.size(), s.scan.size());
  ASSERT_EQ(r.height.size(), s.scan.size());
  EXPECT_EQ(r.points, s.scan.size());
  EXPECT_EQ(r.invalid, 40u);
  EXPECT_GT(r.seeds, 1000u);
  EXPECT_EQ(tin.numVertices(), r.seeds);
  EXPECT_GT(tin.numTriangles(), 0u);
  size_t g = 0, ng = 0, un = 0;
  for (size_t k = 0; k < s.scan.size(); ++k) {
    const uint32_t l = r.labels[k];
    ASSERT_LE(l, 2u);
    g += l == kGround;
    ng += l == kNonGround;
    un += l == kUnclassified;
    if (isInvalid(s.scan.points[k])) {
      EXPECT_EQ(l, kUnclassified) << "invalid point " << k;
      EXPECT_TRUE(std::isnan(r.height[k]));
    }
  }
  EXPECT_EQ(g, r.ground);
  EXPECT_EQ(ng, r.non_ground);
  EXPECT_EQ(un, r.unclassified);
  EXPECT_EQ(r.ground + r.non_ground + r.unclassified, r.points);
  const BinaryMetrics m = binaryMetrics(r.labels, s.truth);
  EXPECT_EQ(m.ignored, 40u);
  RecordProperty("f1", std::to_string(m.f1()));
  EXPECT_GT(m.f1(), 0.95) << "precision " << m.precision() << " recall " << m.recall();
  // Tall object tops are non-ground.
  size_t tops = 0, tops_ng = 0;
  for (size_t k = 0; k < s.scan.size(); ++k) {
    const Point& p = s.scan.points[k];
    if (s.truth[k] == 0 && p.z > groundZ(p.x, p.y) + 1.f) {
      ++tops;
      tops_ng += r.labels[k] == kNonGround;
    }
  }
  ASSERT_GT(tops, 100u);
  RecordProperty("tops_non_ground", std::to_string(double(tops_ng) / double(tops)));
  RecordProperty("seeds", std::to_string(r.seeds) + " of " + std::to_string(r.columns));
  EXPECT_GT(double(tops_ng) / double(tops), 0.98);
}

TEST(GroundPipeline, EstimatorReuseGivesIdenticalResults) {
  const Scene a = makeScene(3), b = makeScene(4);
  GroundEstimator est(syntheticModel());
  const std::vector<uint32_t> first = est.run(a.scan).labels;
  const std::vector<float> first_h = est.run(a.scan).height;
  EXPECT_EQ(est.run(a.scan).labels, first);
  const GroundResult rb = est.run(b.scan);
  EXPECT_EQ(rb.status, Status::kOk);
  EXPECT_EQ(rb.labels.size(), b.scan.size());
  EXPECT_EQ(rb.labels, runGround(b.scan, syntheticModel()).labels);
  const GroundResult& ra = est.run(a.scan);
  EXPECT_EQ(ra.labels, first);
  ASSERT_EQ(ra.height.size(), first_h.size());
  for (size_t k = 0; k < first_h.size(); ++k)
    EXPECT_TRUE(ra.height[k] == first_h[k] || (std::isnan(ra.height[k]) && std::isnan(first_h[k]))) << k;
  EXPECT_EQ(ra.labels, runGround(a.scan, syntheticModel()).labels);
}

TEST(GroundPipeline, EmptyAndAllInvalidScansFail) {
  GroundEstimator est(syntheticModel());
  Scan empty;
  const GroundResult& r0 = est.run(empty);
  EXPECT_EQ(r0.status, Status::kFailed);
  EXPECT_FALSE(r0.message.empty());
  EXPECT_TRUE(r0.labels.empty());

  Scan bad;
  for (int k = 0; k < 100; ++k) bad.points.push_back(k % 3 ? Point{kNaN, 1.f, 2.f, 0.f} : Point{});
  const GroundResult r1 = runGround(bad, syntheticModel());
  EXPECT_EQ(r1.status, Status::kFailed);
  EXPECT_FALSE(r1.message.empty());
  EXPECT_EQ(r1.invalid, 100u);
  EXPECT_EQ(r1.unclassified, 100u);
  EXPECT_EQ(r1.labels, std::vector<uint32_t>(100, kUnclassified));
  EXPECT_STREQ(toString(r1.status), "failed");

  // After a failure the estimator still works.
  const Scene s = makeScene(5);
  EXPECT_EQ(est.run(s.scan).status, Status::kOk);
  EXPECT_EQ(est.run(empty).status, Status::kFailed);
}

TEST(GroundPipeline, NoSeedFails) {
  GroundModel m = syntheticModel();
  m.params.decision_threshold = 1e9;  // nothing is a seed
  const Scene s = makeScene(6);
  const GroundResult r = runGround(s.scan, m);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.seeds, 0u);
  EXPECT_EQ(r.labels, std::vector<uint32_t>(s.scan.size(), kUnclassified));
}

TEST(GroundPipeline, ModelMismatchThrows) {
  GroundModel m = syntheticModel();
  m.params.features.setEnabled({"f1", "f2"});
  EXPECT_THROW(GroundEstimator{m}, Error);
  EXPECT_THROW(runGround(makeScene(7).scan, m), Error);
  GroundModel untrained;
  EXPECT_THROW(GroundEstimator{untrained}, Error);
  GroundModel badp = syntheticModel();
  badp.params.ground_above = -1;
  EXPECT_THROW(GroundEstimator{badp}, Error);
}

TEST(GroundPipeline, HullMaxDistZeroLeavesOutsidePointsUnclassified) {
  // The scene's border lies partly outside the hull of the seeds. With hull_max_dist 0 every
  // point there (but one exactly on a seed) becomes "not classified"; nothing else changes.
  GroundModel m = syntheticModel();
  const Scene s = makeScene(8);
  const GroundResult r = runGround(s.scan, m);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_GT(r.outside_hull, 0u);
  m.params.hull_max_dist = 0;
  const GroundResult z = runGround(s.scan, m);
  ASSERT_EQ(z.status, Status::kOk);
  EXPECT_EQ(z.outside_hull, r.outside_hull);
  EXPECT_GT(z.unclassified, r.unclassified);
  size_t changed = 0;
  for (size_t k = 0; k < s.scan.size(); ++k) {
    if (z.labels[k] == r.labels[k]) continue;
    ++changed;
    EXPECT_EQ(z.labels[k], kUnclassified) << k;
  }
  EXPECT_EQ(changed, z.unclassified - r.unclassified);
  EXPECT_LE(changed, r.outside_hull);
}

// ---- training samples and the column analysis ---------------------------------------------

TEST(GroundSamples, AppendSkipsIgnoredAndChecksSizes) {
  const Scene s = makeScene(9);
  GroundSamples S;
  appendGroundSamples(s.scan, s.truth, sceneParams(), S);
  ColumnGrid g;
  g.build(s.scan, sceneParams().grid);
  EXPECT_EQ(S.dims, 8);
  EXPECT_EQ(S.y.size(), g.numColumns());
  EXPECT_EQ(S.X.size(), S.y.size() * 8);
  size_t pos = 0;
  for (size_t k = 0; k < g.minima().size(); ++k) pos += s.truth[size_t(g.minima()[k])] == 1;
  EXPECT_EQ(size_t(std::count(S.y.begin(), S.y.end(), int8_t(1))), pos);
  // All truth ignored: nothing appended.
  GroundSamples T;
  appendGroundSamples(s.scan, std::vector<uint32_t>(s.scan.size(), 2u), sceneParams(), T);
  EXPECT_TRUE(T.y.empty());
  // Appending a second scan adds its rows.
  appendGroundSamples(s.scan, s.truth, sceneParams(), S);
  EXPECT_EQ(S.y.size(), 2 * g.numColumns());
  // Size mismatch, feature count mismatch.
  EXPECT_THROW(appendGroundSamples(s.scan, std::vector<uint32_t>(3, 1u), sceneParams(), S), Error);
  GroundParams two = sceneParams();
  two.features.setEnabled({"f1", "f2"});
  EXPECT_THROW(appendGroundSamples(s.scan, s.truth, two, S), Error);
}

TEST(GroundTrain, TrainsWhatTheStepsTrainAndNamesTheFailingScan) {
  const Scene a = makeScene(1), b = makeScene(9);
  const std::vector<LabelledScan> scans = {{&a.scan, &a.truth}, {&b.scan, &b.truth}};
  GroundTrainParams tp;
  tp.folds = 3;
  tp.max_samples = 200;
  tp.seed = 7;
  const GroundTrainResult r = trainGroundModel(scans, sceneParams(), tp, "two scenes");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  // The steps by hand: samples of both scans, the same subset, the same SVM.
  GroundSamples S;
  appendGroundSamples(a.scan, a.truth, sceneParams(), S);
  const size_t first = S.y.size();
  appendGroundSamples(b.scan, b.truth, sceneParams(), S);
  EXPECT_EQ(r.scan_samples, (std::vector<size_t>{first, S.y.size() - first}));
  subsampleGroundSamples(S, 200, 7);
  EXPECT_EQ(r.samples, 200u);
  SvmModel svm;
  svm.train(S.X, S.y, S.dims, SvmParams{});
  GroundModel by_hand;
  by_hand.name = "two scenes";
  by_hand.params = sceneParams();
  by_hand.svm = svm;
  by_hand.cv_accuracy = crossValidateSvm(S.X, S.y, S.dims, SvmParams{}, 3);
  EXPECT_EQ(r.model.serialize(), by_hand.serialize());
  EXPECT_GT(r.model.cv_accuracy, 0.8);
  // A truth of the wrong size names its scan; no labelled minimum at all names none.
  const std::vector<uint32_t> short_truth(5, 1u), ignored(b.scan.size(), 2u);
  GroundTrainResult bad = trainGroundModel({{&a.scan, &a.truth}, {&b.scan, &short_truth}}, sceneParams(), tp);
  EXPECT_EQ(bad.status, Status::kFailed);
  EXPECT_EQ(bad.failed_scan, 1);
  EXPECT_NE(bad.message.find("5 labels"), std::string::npos) << bad.message;
  bad = trainGroundModel({{&b.scan, &ignored}}, sceneParams(), tp);
  EXPECT_EQ(bad.status, Status::kFailed);
  EXPECT_EQ(bad.failed_scan, -1);
  // Settings: one fold is refused, the table's ranges hold.
  tp.folds = 1;
  EXPECT_THROW(trainGroundModel(scans, sceneParams(), tp), Error);
  tp.folds = 0;
  tp.svm.C = 0;
  EXPECT_NE(errorOf([&] { tp.validate(); }).find("C"), std::string::npos);
  GroundTrainParams def;
  EXPECT_EQ(std::get<double>(findSetting(GroundTrainParams::settings(), "C")->get(def)), 100.0);
  findSetting(GroundTrainParams::settings(), "max_samples")->set(def, int64_t(1234));
  EXPECT_EQ(def.max_samples, 1234u);
}

TEST(GroundTrain, TuningPicksTheBestMeanF1) {
  const Scene a = makeScene(3);
  const std::vector<LabelledScan> scans = {{&a.scan, &a.truth}};
  const std::vector<double> candidates = {0.05, 0.3, 3.0};
  const GroundAboveTuning t = tuneGroundAbove(syntheticModel(), scans, candidates);
  ASSERT_EQ(t.status, Status::kOk) << t.message;
  ASSERT_EQ(t.mean_f1.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    GroundModel m = syntheticModel();
    m.params.ground_above = candidates[k];
    EXPECT_DOUBLE_EQ(t.mean_f1[k], binaryMetrics(runGround(a.scan, m).labels, a.truth).f1()) << k;
  }
  const size_t best = size_t(std::max_element(t.mean_f1.begin(), t.mean_f1.end()) - t.mean_f1.begin());
  EXPECT_EQ(t.best, candidates[best]);
  EXPECT_THROW(tuneGroundAbove(syntheticModel(), scans, {}), Error);
  EXPECT_THROW(tuneGroundAbove(syntheticModel(), scans, {-1.0}), Error);
}

TEST(ColumnAnalysis, TinyExact) {
  // 0.5 m columns along x (y = 0.25):
  //   A x 0.25: ground z 0.0, ground z 0.2            -> only ground
  //   B x 0.75: non-ground z 1, z 2                    -> only non-ground
  //   C x 1.25: ground z 0.1 (lowest), non-ground 1.5  -> both, ground selected
  //   D x 1.75: non-ground z -0.5 (lowest), ground 0.1 -> both, non-ground selected
  //   E x 2.25: ignored z 0.3                          -> no truth
  //   F x 2.75: ignored z 0 (lowest), ground z 0.5     -> only ground
  // plus a NaN point with truth 1 (skipped).
  Scan s;
  std::vector<uint32_t> t;
  auto add = [&](float x, float z, uint32_t l) {
    s.points.push_back({x, 0.25f, z, 0.f});
    t.push_back(l);
  };
  add(0.25f, 0.0f, 1);
  add(0.3f, 0.2f, 1);
  add(0.75f, 1.f, 0);
  add(0.7f, 2.f, 0);
  add(1.25f, 0.1f, 1);
  add(1.3f, 1.5f, 0);
  add(1.75f, -0.5f, 0);
  add(1.8f, 0.1f, 1);
  add(2.25f, 0.3f, 2);
  add(2.75f, 0.f, 2);
  add(2.8f, 0.5f, 1);
  add(kNaN, 0.f, 1);
  const ColumnAnalysis a = analyzeColumns(s, t, ColumnGridParams{});
  EXPECT_EQ(a.points, 12u);
  EXPECT_EQ(a.columns, 6u);
  EXPECT_EQ(a.only_ground, 2u);
  EXPECT_EQ(a.only_non_ground, 1u);
  EXPECT_EQ(a.both_ground_selected, 1u);
  EXPECT_EQ(a.both_non_ground_selected, 1u);
  EXPECT_EQ(a.no_truth, 1u);
  EXPECT_DOUBLE_EQ(a.accuracyBoth(), 0.5);
  EXPECT_THROW(analyzeColumns(s, std::vector<uint32_t>(5, 1u), ColumnGridParams{}), Error);
  EXPECT_EQ(ColumnAnalysis{}.accuracyBoth(), 0.0);
}

// ---- real data -----------------------------------------------------------------------------

TEST(GroundRealData, VehicleModelOnRellis3d) {
  TERRAMAP_REQUIRE_SHARED(bin, "rellis3d_000104/000104.bin");
  TERRAMAP_REQUIRE_SHARED(lab, "rellis3d_000104/000104.label");
  const GroundModel model = GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  const Scan scan = io::readScan(bin);
  std::vector<uint32_t> classes = io::readLabelFile(lab, scan.size());
  for (auto& c : classes) c = io::labelClass(c);
  const auto truth = groundTruthFromClasses(classes, {1, 3, 10, 23, 31, 33}, {0});
  const GroundResult r = runGround(scan, model);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const BinaryMetrics m = binaryMetrics(r.labels, truth);
  RecordProperty("f1", std::to_string(m.f1()));
  EXPECT_GE(m.f1(), 0.955) << "precision " << m.precision() << " recall " << m.recall();
  EXPECT_GT(m.total(), 50000u);
}

}  // namespace
}  // namespace terramap

// ---- seed checks and labelling rules --------------------------------------------------------

namespace terramap {
namespace {

/// A flat 10 x 10 m ground patch at z = 0 (0.25 m lattice), seen from (0, 0, 1.7).
Scan flatPatch() {
  Scan s;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) s.points.push_back({-5.f + 0.25f * i + 0.1f, -5.f + 0.25f * j + 0.1f, 0.f, 0.f});
  return s;
}

/// A model whose SVM marks every column minimum as ground (decision threshold far below),
/// so the seed checks alone decide.
GroundModel acceptAllModel() {
  GroundModel m = syntheticModel();
  m.params.decision_threshold = -1e9;
  return m;
}

TEST(GroundSeedChecks, SlopeCheckDropsAFloatingSeed) {
  Scan s = flatPatch();
  // One column (x, y in [2.0, 2.5)) whose only point floats 2 m up: its minimum is a seed
  // candidate 2 m above seeds 0.5 m away, far steeper than 30 degrees.
  s.points.erase(std::remove_if(s.points.begin(), s.points.end(),
                                [](const Point& p) { return p.x >= 2.f && p.x < 2.5f && p.y >= 2.f && p.y < 2.5f; }),
                 s.points.end());
  s.points.push_back({2.2f, 2.2f, 2.0f, 0.f});
  GroundModel m = acceptAllModel();
  m.params.structure_ground_above = 1e9;  // isolate the seed check
  m.params.seed_radius = 2.0;
  GroundEstimator on(m);
  const GroundResult& r = on.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seeds_dropped, 1u);
  EXPECT_EQ(r.labels.back(), uint32_t(kNonGround));
  EXPECT_NEAR(r.height.back(), 2.0f, 1e-4f);
  m.params.seed_radius = 0;  // off: the floating minimum becomes a seed and lifts the TIN
  GroundEstimator off(m);
  const GroundResult& r2 = off.run(s);
  EXPECT_EQ(r2.seeds_dropped, 0u);
  EXPECT_EQ(r2.labels.back(), uint32_t(kGround));
}

TEST(GroundSeedChecks, LowOutlierIsDropped) {
  Scan s = flatPatch();
  s.points.push_back({0.3f, 0.3f, -3.0f, 0.f});  // a multipath return 3 m below the ground
  GroundModel m = acceptAllModel();
  m.params.seed_radius = 0;
  m.params.low_outlier_radius = 1.0;
  m.params.low_outlier_depth = 1.0;
  GroundEstimator est(m);
  const GroundResult& r = est.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seeds_dropped, 1u);
  EXPECT_EQ(r.labels.back(), uint32_t(kNonGround));  // 3 m below the TIN > ground_below 0.5 m
  // Every ground point stays ground: the TIN was not pulled down.
  for (size_t k = 0; k + 1 < s.size(); ++k) ASSERT_EQ(r.labels[k], uint32_t(kGround)) << k;
}

TEST(GroundLabelRules, VerticalStructureLowersTheLimit) {
  Scan s = flatPatch();
  // A trunk in the column [1.0, 1.5) x [1.0, 1.5): points from 0.1 m to 1.5 m. Its 0.1 m foot
  // is ground under the flat limit (0.3 m) but not in a structure column (limit 0.05 m).
  const size_t foot = s.size();
  for (int k = 1; k <= 15; ++k) s.points.push_back({1.2f, 1.2f, 0.1f * float(k), 0.f});
  // Grass 0.2 m high in an open column stays ground.
  s.points.push_back({-2.2f, -2.2f, 0.2f, 0.f});
  GroundModel m = acceptAllModel();
  m.params.ground_above = 0.3;
  m.params.structure_low = 0.3;
  m.params.structure_high = 2.0;
  m.params.structure_ground_above = 0.05;
  GroundEstimator est(m);
  const GroundResult& r = est.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.height[foot], 0.1f, 1e-4f);
  EXPECT_EQ(r.labels[foot], uint32_t(kNonGround));
  EXPECT_EQ(r.labels.back(), uint32_t(kGround));
  m.params.structure_ground_above = 1e9;  // rule off
  GroundEstimator off(m);
  EXPECT_EQ(off.run(s).labels[foot], uint32_t(kGround));
}

TEST(GroundLabelRules, SlopeAllowanceRaisesTheLimitOnSlopes) {
  // A 45-degree plane z = x; a point 0.4 m above it is non-ground with a flat 0.3 m limit and
  // ground with 0.3 + 0.2 * 1 (gradient 1) = 0.5 m.
  Scan s;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const float x = 0.5f * i + 0.25f, y = 0.5f * j + 0.25f;
      s.points.push_back({x, y, x, 0.f});
    }
  s.points.push_back({5.1f, 5.1f, 5.1f + 0.4f, 0.f});
  GroundModel m = acceptAllModel();
  m.params.seed_radius = 0;
  m.params.structure_ground_above = 1e9;
  m.params.ground_above = 0.3;
  GroundEstimator flat(m);
  EXPECT_EQ(flat.run(s).labels.back(), uint32_t(kNonGround));
  m.params.ground_above_slope = 0.2;
  GroundEstimator sloped(m);
  EXPECT_EQ(sloped.run(s).labels.back(), uint32_t(kGround));
}

TEST(GroundSeedChecks, DensificationRejectsARoof) {
  // Flat ground at z = 0 over 60 x 60 m (1 m lattice) with a 12 x 12 m roof 6 m up in the
  // middle. With 1 m columns every roof column minimum is a candidate seed (the SVM accepts
  // everything here); densification from the lowest seed of each 20 m square must reject the
  // roof, so roof points end up non-ground.
  Scan s;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      const float x = float(i) + 0.5f, y = float(j) + 0.5f;
      const bool roof = x > 24 && x < 36 && y > 24 && y < 36;
      s.points.push_back({x, y, roof ? 6.f : 0.f, 0.f});
    }
  GroundModel m = acceptAllModel();
  m.params.grid.cell_size = 1.0;
  m.params.seed_radius = 0;
  m.params.structure_ground_above = 1e9;
  m.params.densify_cell = 20;
  GroundEstimator est(m);
  const GroundResult& r = est.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  size_t roof_ground = 0, ground_ground = 0, roof = 0;
  for (size_t k = 0; k < s.size(); ++k) {
    const bool is_roof = s.points[k].z > 1.f;
    roof += is_roof;
    (is_roof ? roof_ground : ground_ground) += r.labels[k] == kGround;
  }
  EXPECT_EQ(roof_ground, 0u);
  EXPECT_EQ(ground_ground, s.size() - roof);
  m.params.densify_cell = 0;  // off: the roof seeds lift the TIN and stay "ground"
  GroundEstimator off(m);
  const GroundResult& r2 = off.run(s);
  size_t roof_ground_off = 0;
  for (size_t k = 0; k < s.size(); ++k) roof_ground_off += (s.points[k].z > 1.f && r2.labels[k] == kGround);
  EXPECT_GT(roof_ground_off, 100u);
}

}  // namespace
}  // namespace terramap

namespace terramap {
namespace {

TEST(GroundLabelRules, OutsideTheHullUsesTheNearestVertexWithinHullMaxDist) {
  // A flat seeded patch (x, y in [-4.9, 4.85], z = 0) and two probes 4 m up in their own
  // columns, which the slope check drops as seeds, so they lie outside the TIN's hull: one 1 m
  // beyond the patch edge (within hull_max_dist = 2 m: judged against its nearest vertex,
  // height 4 m, non-ground) and one 3.5 m beyond (not classified).
  Scan s = flatPatch();  // x, y in [-4.9, 4.85], z = 0
  s.points.push_back({5.85f, 2.6f, 4.0f, 0.f});
  s.points.push_back({8.35f, 2.6f, 4.0f, 0.f});
  GroundModel m = acceptAllModel();
  m.params.seed_radius = 5.0;
  m.params.structure_ground_above = 1e9;
  m.params.hull_max_dist = 2.0;
  GroundEstimator est(m);
  const GroundResult& r = est.run(s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seeds_dropped, 2u);
  // The probes, and patch points beyond the hull of the columns' first (lowest) points.
  EXPECT_GE(r.outside_hull, 2u);
  for (size_t k = 0; k + 2 < s.size(); ++k) {
    ASSERT_EQ(r.labels[k], uint32_t(kGround)) << k;  // patch points: height 0 wherever judged
    ASSERT_NEAR(r.height[k], 0.f, 1e-6f) << k;
  }
  const size_t near = s.size() - 2, far = s.size() - 1;
  EXPECT_NEAR(r.height[near], 4.0f, 1e-5f);
  EXPECT_EQ(r.labels[near], uint32_t(kNonGround));
  EXPECT_TRUE(std::isnan(r.height[far]));
  EXPECT_EQ(r.labels[far], uint32_t(kUnclassified));
  // A larger hull_max_dist reaches the far probe too.
  m.params.hull_max_dist = 4.0;
  GroundEstimator wide(m);
  const GroundResult& r2 = wide.run(s);
  EXPECT_NEAR(r2.height[far], 4.0f, 1e-5f);
  EXPECT_EQ(r2.labels[far], uint32_t(kNonGround));
}

}  // namespace
}  // namespace terramap
