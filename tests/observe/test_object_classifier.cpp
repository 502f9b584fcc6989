// The human / vehicle classifier of Yi, Song & Cho 2014 §3.2 (lib/observe/object_classifier):
// eq. (3) edge-histogram features on synthetic crops, training on synthetic classes, the model
// file's round trip and strict parsing, grouped folds, and the shipped data/models/object.model.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/observe/object_classifier.hpp"
#include "terramap/observe/object_settings.hpp"
#include "settings_check.hpp"
#include "terramap/vision/edge_histogram.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

cv::Mat verticalStripes(int w, int h, int period) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = (x / (period / 2)) % 2 ? cv::Vec3b(230, 230, 230) : cv::Vec3b(20, 20, 20);
  return m;
}

/// Sum of features [from, from + 5).
double binSum(const std::vector<float>& f, size_t from) {
  return std::accumulate(f.begin() + long(from), f.begin() + long(from + 5), 0.0);
}

TEST(ObjectClassifierParams, SettingsTablesHaveTheStructsDefaultsAndReachEachField) {
  testing::expectBoundToTheirFields(objectFeatureSettings(), objectFeatureSettingInfo(), ObjectFeatureParams{});
  testing::expectBoundToTheirFields(objectTrainSettings(), objectTrainSettingInfo(), ObjectTrainParams{});
}

TEST(ObjectFeatures, DimsAndNames) {
  ObjectFeatureParams p;
  EXPECT_EQ(p.dims(), 5 + 16 * 5);  // global + 4x4 grid
  EXPECT_FALSE(p.shape);
  EXPECT_EQ(objectFeatureNames(p).size(), size_t(p.dims()));
  EXPECT_EQ(objectFeatureNames(p)[4], "non");
  EXPECT_EQ(objectFeatureNames(p)[5], "v_r0c0");
  const cv::Mat crop = verticalStripes(40, 60, 8);
  EXPECT_EQ(objectFeatures(crop, cv::Mat(), p).size(), size_t(p.dims()));
  p.shape = true;
  EXPECT_EQ(p.dims(), 86);
  EXPECT_EQ(objectFeatureNames(p).back(), "aspect");
  EXPECT_EQ(objectFeatures(crop, cv::Mat(), p).size(), 86u);
  p.grid = 1;
  p.shape = false;
  EXPECT_EQ(p.dims(), 5);
  EXPECT_EQ(objectFeatures(crop, cv::Mat(), p).size(), 5u);
}

TEST(ObjectFeatures, VerticalStripesGiveVerticalEdges) {
  ObjectFeatureParams p;
  // 64x96 resized to 32x48: stripes of 2 px in the histogram image; every block that straddles
  // a boundary is a vertical edge.
  const std::vector<float> f = objectFeatures(verticalStripes(64, 96, 8), cv::Mat(), p);
  EXPECT_GT(f[kEdgeVertical], 0.4f);
  EXPECT_FLOAT_EQ(f[kEdgeHorizontal], 0.f);
  EXPECT_FLOAT_EQ(f[kEdge45], 0.f);
  EXPECT_FLOAT_EQ(f[kEdge135], 0.f);
  // Rotated, the stripes are horizontal edges.
  cv::Mat rot;
  cv::rotate(verticalStripes(96, 64, 8), rot, cv::ROTATE_90_CLOCKWISE);
  const std::vector<float> g = objectFeatures(rot, cv::Mat(), p);
  EXPECT_GT(g[kEdgeHorizontal], 0.4f);
  EXPECT_FLOAT_EQ(g[kEdgeVertical], 0.f);
}

TEST(ObjectFeatures, FlatCropIsAllNonEdge) {
  ObjectFeatureParams p;
  const cv::Mat flat(50, 30, CV_8UC3, cv::Scalar(90, 120, 150));
  const std::vector<float> f = objectFeatures(flat, cv::Mat(), p);
  for (size_t k = 0; k < f.size(); ++k) EXPECT_FLOAT_EQ(f[k], k % 5 == 4 ? 1.f : 0.f) << k;
  // Grey input works the same.
  const cv::Mat grey(50, 30, CV_8UC1, cv::Scalar(7));
  EXPECT_EQ(objectFeatures(grey, cv::Mat(), p), f);
}

TEST(ObjectFeatures, NormalisedZeroToOneAndHistogramsSumToOne) {
  ObjectFeatureParams p;
  p.shape = true;
  cv::Mat noise(77, 41, CV_8UC3);
  cv::randu(noise, 0, 256);
  const std::vector<float> f = objectFeatures(noise, cv::Mat(), p);
  for (float v : f) {
    EXPECT_GE(v, 0.f);
    EXPECT_LE(v, 1.f);
  }
  for (size_t from = 0; from + 5 <= size_t(p.dims()) - 1; from += 5) EXPECT_NEAR(binSum(f, from), 1.0, 1e-5) << from;
  EXPECT_LT(f[kEdgeNone], 0.5f);  // noise is mostly edges
  // Aspect of the whole crop: 41 / 77 as a / (1 + a).
  EXPECT_NEAR(f.back(), 41.0 / (41.0 + 77.0), 1e-6);
}

TEST(ObjectFeatures, MaskOnlySetsTheShapeBox) {
  ObjectFeatureParams p;
  p.shape = true;
  cv::Mat crop(100, 100, CV_8UC3);
  cv::randu(crop, 0, 256);
  cv::Mat mask(100, 100, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(30, 10, 40, 80)).setTo(255);  // a 40x80 object: aspect 0.5
  const std::vector<float> with = objectFeatures(crop, mask, p), without = objectFeatures(crop, cv::Mat(), p);
  EXPECT_NEAR(with.back(), 0.5 / 1.5, 1e-6);
  EXPECT_NEAR(without.back(), 0.5, 1e-6);
  // The edge histograms ignore the mask.
  EXPECT_TRUE(std::equal(with.begin(), with.end() - 1, without.begin()));
  // An all-zero mask counts as none.
  EXPECT_EQ(objectFeatures(crop, cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), p), without);
  // Without shape the mask changes nothing.
  p.shape = false;
  EXPECT_EQ(objectFeatures(crop, mask, p), objectFeatures(crop, cv::Mat(), p));
}

/// A white / dark step edge at 45 degrees in image units (white where x > y + offset).
cv::Mat diagonalStep(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<uint8_t>(y, x) = x > y + (w - h) / 2 ? 230 : 20;
  return m;
}

TEST(ObjectFeatures, KeepAspectKeepsEdgeDirections) {
  // A wide crop (3:1, a side-view vehicle's shape): stretched to the 24x32 frame its 45 degree
  // edge turns steep (mostly vertical blocks); with the aspect kept it stays diagonal.
  const cv::Mat wide = diagonalStep(150, 50);
  ObjectFeatureParams keep;
  EXPECT_EQ(keep.fit, ObjectFeatureParams::kKeepAspect);
  ObjectFeatureParams stretch = keep;
  stretch.fit = ObjectFeatureParams::kStretch;
  const std::vector<float> k = objectFeatures(wide, cv::Mat(), keep), s = objectFeatures(wide, cv::Mat(), stretch);
  EXPECT_GT(k[kEdge45] + k[kEdge135], 2 * k[kEdgeVertical]);
  EXPECT_GT(s[kEdgeVertical], s[kEdge45] + s[kEdge135]);
  EXPECT_EQ(k.size(), s.size());
  for (size_t from = 0; from + 5 <= k.size(); from += 5) EXPECT_NEAR(binSum(k, from), 1.0, 1e-5) << from;
  // A crop of the frame's aspect gives the same features either way (both resize to 24x32).
  const cv::Mat same = diagonalStep(48, 64);
  EXPECT_EQ(objectFeatures(same, cv::Mat(), keep), objectFeatures(same, cv::Mat(), stretch));
  // Extreme aspects stay valid (each side at least max(8, grid + 1)).
  EXPECT_EQ(objectFeatures(cv::Mat(2, 400, CV_8UC1, cv::Scalar(9)), cv::Mat(), keep).size(), size_t(keep.dims()));
}

TEST(ObjectFeatures, FitMustBeKnown) {
  ObjectFeatureParams p;
  p.fit = ObjectFeatureParams::Fit(2);
  EXPECT_THROW(p.validate(), Error);
}

TEST(ObjectFeatures, BadInputThrows) {
  ObjectFeatureParams p;
  EXPECT_THROW(objectFeatures(cv::Mat(), cv::Mat(), p), Error);
  EXPECT_THROW(objectFeatures(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0)), cv::Mat(), p), Error);
  const cv::Mat crop(20, 20, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(objectFeatures(crop, cv::Mat(10, 20, CV_8UC1, cv::Scalar(1)), p), Error);
  EXPECT_THROW(objectFeatures(crop, cv::Mat(20, 20, CV_8UC3, cv::Scalar(1)), p), Error);
  p.grid = 9;
  EXPECT_THROW(objectFeatures(crop, cv::Mat(), p), Error);
  p.grid = 4;
  p.edge_threshold = 0;
  EXPECT_THROW(p.validate(), Error);
}

// ---------------------------------------------------------------------------------------------
// Synthetic classes: "persons" are tall bright bars (vertical edges), "vehicles" wide boxes with
// horizontal bands, "other" noisy texture; random size, position and brightness.

cv::Mat syntheticCrop(int cls, std::mt19937& rng) {
  std::uniform_int_distribution<int> u(0, 1000);
  const int w = cls == kObjectPerson ? 40 + u(rng) % 30 : 60 + u(rng) % 30, h = cls == kObjectPerson ? 90 + u(rng) % 40 : 50 + u(rng) % 30;
  const int bg = 60 + u(rng) % 80;
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(bg, bg, bg));
  if (cls == kObjectPerson) {
    const int bw = w / 3 + u(rng) % 5, x0 = w / 2 - bw / 2 + u(rng) % 5 - 2;
    cv::rectangle(m, cv::Rect(x0, h / 10, bw, h * 8 / 10), cv::Scalar(220, 200, 210), cv::FILLED);
  } else if (cls == kObjectVehicle) {
    for (int y = h / 5; y < h * 4 / 5; y += 6 + u(rng) % 3)
      cv::rectangle(m, cv::Rect(2, y, w - 4, 3), cv::Scalar(10, 10, 10), cv::FILLED);
  } else {
    cv::Mat n(h, w, CV_8UC3);
    cv::randu(n, 0, 90);
    m += n;
  }
  cv::Mat noise(h, w, CV_8UC3);
  cv::randu(noise, 0, 6);
  m += noise;
  return m;
}

ObjectSamples syntheticSamples(const std::vector<int>& classes, int per_class, unsigned seed, const ObjectFeatureParams& fp,
                               int group_size = 5) {
  std::mt19937 rng(seed);
  ObjectSamples s;
  s.dims = fp.dims();
  int group = 0;
  for (int c : classes) {
    for (int k = 0; k < per_class; ++k) {
      const std::vector<float> f = objectFeatures(syntheticCrop(c, rng), cv::Mat(), fp);
      s.X.insert(s.X.end(), f.begin(), f.end());
      s.y.push_back(uint8_t(c));
      s.group.push_back(group + k / group_size);
    }
    group += (per_class + group_size - 1) / group_size;
  }
  return s;
}

ObjectTrainParams smallGrid() {
  ObjectTrainParams tp;
  tp.C_grid = {1.0, 10.0};
  tp.gamma_grid = {0.01, 0.1};
  tp.folds = 5;
  return tp;
}

TEST(ObjectTraining, SeparatesSyntheticClasses) {
  ObjectFeatureParams fp;
  fp.grid = 2;
  const ObjectSamples s = syntheticSamples({kObjectPerson, kObjectVehicle, kObjectOther}, 30, 7, fp);
  ObjectModel m;
  const ObjectTrainResult r = trainObjectModel(s, fp, smallGrid(), m);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_EQ(r.cv.size(), 4u);
  EXPECT_GT(r.cv_accuracy, 0.9);
  EXPECT_GT(r.train_accuracy, 0.95);
  EXPECT_EQ(r.samples[0], 30u);
  EXPECT_EQ(r.samples[2], 30u);
  EXPECT_EQ(m.classes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.pairs.size(), 3u);
  size_t conf_total = 0, diag = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      conf_total += r.confusion[size_t(i)][size_t(j)];
      if (i == j) diag += r.confusion[size_t(i)][size_t(j)];
    }
  EXPECT_EQ(conf_total, s.size());
  EXPECT_NEAR(double(diag) / double(conf_total), r.cv_accuracy, 1e-12);
  // New crops of each class (another seed) are classified right.
  std::mt19937 rng(99);
  int ok = 0;
  for (int k = 0; k < 30; ++k) {
    const int c = k % 3;
    ok += classifyObject(m, syntheticCrop(c, rng), cv::Mat()) == c;
  }
  EXPECT_GE(ok, 27);
  EXPECT_DOUBLE_EQ(objectVote(kObjectPerson), 1.0);
  EXPECT_DOUBLE_EQ(objectVote(kObjectVehicle), -1.0);
  EXPECT_DOUBLE_EQ(objectVote(kObjectOther), 0.0);
  EXPECT_STREQ(objectClassName(kObjectVehicle), "vehicle");
}

TEST(ObjectTraining, OneClassFailsAndBadSizesThrow) {
  ObjectFeatureParams fp;
  fp.grid = 1;
  ObjectSamples s = syntheticSamples({kObjectPerson}, 10, 1, fp);
  ObjectModel m;
  const ObjectTrainResult r = trainObjectModel(s, fp, smallGrid(), m);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("at least two classes"), std::string::npos) << r.message;
  EXPECT_FALSE(m.trained());
  ObjectFeatureParams other = fp;
  other.grid = 2;
  EXPECT_THROW(trainObjectModel(s, other, smallGrid(), m), Error);  // dims differ
  s.group.pop_back();
  EXPECT_THROW(trainObjectModel(s, fp, smallGrid(), m), Error);
}

TEST(ObjectTraining, GroupedFoldsNeverSplitAGroup) {
  ObjectSamples s;
  s.dims = 1;
  std::mt19937 rng(3);
  // Groups of uneven sizes, three classes, not in order.
  for (int g = 0; g < 37; ++g) {
    const int n = 1 + int(rng() % 9), c = int(rng() % 3);
    for (int k = 0; k < n; ++k) {
      s.X.push_back(0.f);
      s.y.push_back(uint8_t(c));
      s.group.push_back(100 - g);
    }
  }
  const std::vector<int> fold = groupedFolds(s, 10, 1);
  ASSERT_EQ(fold.size(), s.size());
  std::map<int, int> of;
  std::set<int> used;
  for (size_t k = 0; k < s.size(); ++k) {
    ASSERT_GE(fold[k], 0);
    ASSERT_LT(fold[k], 10);
    used.insert(fold[k]);
    const auto it = of.emplace(s.group[k], fold[k]).first;
    EXPECT_EQ(it->second, fold[k]) << "group " << s.group[k] << " is split";
  }
  EXPECT_EQ(used.size(), 10u);
  EXPECT_EQ(groupedFolds(s, 10, 1), fold);  // deterministic
  EXPECT_NE(groupedFolds(s, 10, 2), fold);  // seeded
  // Fewer groups than folds: some folds stay empty, none is split.
  ObjectSamples t;
  t.dims = 1;
  for (int k = 0; k < 6; ++k) {
    t.X.push_back(0.f);
    t.y.push_back(uint8_t(k % 2));
    t.group.push_back(k / 2 * 2 + k % 2);  // groups 0,1,2,3,4,5 -> each its own
  }
  const std::vector<int> tf = groupedFolds(t, 10, 1);
  EXPECT_EQ(std::set<int>(tf.begin(), tf.end()).size(), 6u);
}

TEST(ObjectTraining, SplitEvaluation) {
  ObjectFeatureParams fp;
  fp.grid = 2;
  const ObjectSamples s = syntheticSamples({kObjectPerson, kObjectVehicle}, 20, 5, fp);
  std::vector<size_t> tr, te;
  for (size_t k = 0; k < s.size(); ++k) (k % 4 == 0 ? te : tr).push_back(k);
  const ObjectSplitResult r = evaluateObjectSplit(s, tr, te, 10.0, 0.01);
  EXPECT_EQ(r.tested, te.size());
  EXPECT_GT(r.accuracy, 0.9);
  EXPECT_THROW(evaluateObjectSplit(s, {}, te, 10.0, 0.01), Error);
  EXPECT_THROW(evaluateObjectSplit(s, tr, {s.size()}, 10.0, 0.01), Error);
  // A training set of one class predicts it.
  std::vector<size_t> persons;
  for (size_t k = 0; k < s.size(); ++k)
    if (s.y[k] == kObjectPerson) persons.push_back(k);
  const ObjectSplitResult one = evaluateObjectSplit(s, persons, te, 10.0, 0.01);
  EXPECT_EQ(one.confusion[1][0], one.tested - one.confusion[0][0]);
}

// ---------------------------------------------------------------------------------------------
// Model file

ObjectModel smallModel() {
  ObjectFeatureParams fp;
  fp.grid = 2;
  fp.shape = true;
  const ObjectSamples s = syntheticSamples({kObjectPerson, kObjectVehicle}, 15, 11, fp);
  ObjectModel m;
  const ObjectTrainResult r = trainObjectModel(s, fp, smallGrid(), m);
  EXPECT_EQ(r.status, Status::kOk);
  return m;
}

std::string replaceLine(const std::string& text, const std::string& key, const std::string& line) {
  std::istringstream in(text);
  std::string out, l;
  bool done = false;
  while (std::getline(in, l)) {
    if (!done && l.rfind(key + " ", 0) == 0) {
      if (!line.empty()) out += line + "\n";
      done = true;
    } else {
      out += l + "\n";
    }
  }
  EXPECT_TRUE(done) << key;
  return out;
}

void expectModelError(const std::string& text, const std::string& part) {
  try {
    ObjectModel::deserialize(text);
    ADD_FAILURE() << "no error, expected '" << part << "'";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("object model"), std::string::npos) << w;
    EXPECT_NE(w.find(part), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
}

TEST(ObjectModelFile, RoundTrip) {
  const ObjectModel m = smallModel();
  ASSERT_TRUE(m.trained());
  const std::string text = m.serialize();
  EXPECT_EQ(text.rfind("terramap-object-model 1\n", 0), 0u);
  const ObjectModel back = ObjectModel::deserialize(text);
  EXPECT_EQ(back.serialize(), text);
  EXPECT_EQ(back.classes, m.classes);
  EXPECT_EQ(back.features.grid, 2);
  EXPECT_TRUE(back.features.shape);
  EXPECT_DOUBLE_EQ(back.C, m.C);
  EXPECT_DOUBLE_EQ(back.gamma, m.gamma);
  std::mt19937 rng(5);
  for (int k = 0; k < 10; ++k) {
    const cv::Mat c = syntheticCrop(k % 2, rng);
    EXPECT_EQ(classifyObject(back, c, cv::Mat()), classifyObject(m, c, cv::Mat()));
  }
}

TEST(ObjectModelFile, FitIsStoredAndRequired) {
  ObjectModel m = smallModel();
  m.features.fit = ObjectFeatureParams::kStretch;
  const std::string text = m.serialize();
  EXPECT_NE(text.find("\nfit 0\n"), std::string::npos);
  EXPECT_EQ(ObjectModel::deserialize(text).features.fit, ObjectFeatureParams::kStretch);
  std::string missing = text;
  missing.erase(missing.find("fit 0\n"), 6);
  EXPECT_THROW(ObjectModel::deserialize(missing), Error);
  std::string bad = text;
  bad.replace(bad.find("fit 0\n"), 6, "fit 7\n");
  EXPECT_THROW(ObjectModel::deserialize(bad), Error);
}

TEST(ObjectModelFile, FloatClassifierAgreesWithTheModel) {
  const ObjectModel m = smallModel();
  const ObjectClassifier oc(m);
  std::mt19937 rng(21);
  int same = 0;
  for (int k = 0; k < 40; ++k) {
    const cv::Mat c = syntheticCrop(k % 3, rng);
    same += oc.classify(c, cv::Mat()) == classifyObject(m, c, cv::Mat());
  }
  EXPECT_GE(same, 39);
  EXPECT_THROW(ObjectClassifier{ObjectModel{}}, Error);
}

TEST(ObjectModelFile, StrictParsing) {
  const std::string text = smallModel().serialize();
  expectModelError("terramap-terrain-model 1\n", "first word");
  expectModelError(text.substr(0, text.size() - 1), "newline");
  expectModelError(replaceLine(text, "grid", "grid 2\ngrid 2"), "duplicate key 'grid'");
  expectModelError(replaceLine(text, "grid", "grid 2\nspeed 3"), "unknown key 'speed'");
  expectModelError(replaceLine(text, "grid", "grid 0x2"), "grid");
  expectModelError(replaceLine(text, "grid", "grid 9"), "grid");
  expectModelError(replaceLine(text, "width", "width 4"), "width");
  expectModelError(replaceLine(text, "edge_threshold", "edge_threshold 1e999"), "edge_threshold");
  expectModelError(replaceLine(text, "edge_threshold", "edge_threshold -1"), "edge_threshold");
  expectModelError(replaceLine(text, "shape", "shape 2"), "shape");
  expectModelError(replaceLine(text, "dims", "dims 85"), "an SVM has 26 features, expected 85");
  expectModelError(replaceLine(text, "grid", "grid 3"), "dims 26 does not match the feature settings (51)");
  expectModelError(replaceLine(text, "dims", ""), "'pair' before 'dims'");
  expectModelError(replaceLine(text, "classes", "classes 1 0"), "ascending");
  expectModelError(replaceLine(text, "classes", "classes 0 1 2"), "expected pair 0 2");
  expectModelError(replaceLine(text, "classes", "classes 0 3"), "classes");
  expectModelError(replaceLine(text, "gamma", "gamma 0"), "gamma");
  expectModelError(replaceLine(text, "C", ""), "incomplete");
  // The pair block cut short, or missing.
  const size_t at = text.find("pair ");
  ASSERT_NE(at, std::string::npos);
  expectModelError(text.substr(0, at), "expected pair 0 1 (missing)");
  const size_t mid = text.find('\n', at + (text.size() - at) / 2);
  expectModelError(text.substr(0, mid + 1), "truncated");
}

TEST(ObjectModelFile, ShippedModelLoads) {
  const std::string path = std::string(TERRAMAP_SOURCE_DIR) + "/data/models/object.model";
  std::ifstream f(path, std::ios::binary);
  ASSERT_TRUE(f.good()) << path << " is missing (scripts/train_object_model rebuilds it)";
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const ObjectModel m = ObjectModel::deserialize(text);
  EXPECT_EQ(m.serialize(), text);  // read back byte for byte
  EXPECT_EQ(m.classes, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(m.features.shape);  // crop aspect ratios are no object cue
  EXPECT_EQ(m.features.dims(), 85);
  // Trained with the code's default features (scripts/train_object_model after a feature change).
  const ObjectFeatureParams def;
  EXPECT_EQ(m.features.fit, def.fit);
  EXPECT_EQ(m.features.width, def.width);
  EXPECT_EQ(m.features.height, def.height);
  EXPECT_EQ(m.features.grid, def.grid);
  EXPECT_DOUBLE_EQ(m.features.edge_threshold, def.edge_threshold);
  // Its training crops (when the shared data is here) come back as their class.
  const std::string crops = terramap::testing::sharedData("object_crops");
  if (crops.empty()) return;
  int ok = 0, n = 0;
  for (const auto& [dir, cls] : std::vector<std::pair<std::string, int>>{
           {"person", 0}, {"vehicle/GTI_Far", 1}, {"vehicle/KITTI_extracted", 1}, {"non_vehicle/GTI", 2}}) {
    int k = 0;
    for (const auto& e : std::filesystem::directory_iterator(crops + "/" + dir)) {
      if (k++ == 10) break;
      ok += classifyObject(m, io::readColorImage(e.path().string()), cv::Mat()) == cls;
      ++n;
    }
  }
  EXPECT_GE(ok, n - 2) << ok << " of " << n;
}

}  // namespace
}  // namespace terramap
