// terramap object-train as a user runs it: folders of crops in, a model and its params.yaml out;
// bad input (an unreadable image, an empty folder, a missing flag) gives one line naming the
// problem, a non-zero exit and no model. A small run on the shared crops (skipped without them).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgproc.hpp>

#include "camera_test_util.hpp"
#include "cli_util.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = TERRAMAP_EXE;


std::string trainCmd(const std::string& extra) { return "'" + kExe + "' object-train " + extra; }

void expectNoModel(const TempDir& d, const std::string& model) {
  EXPECT_FALSE(fs::exists(d / model));
  EXPECT_FALSE(fs::exists(d / (model + ".params.yaml")));
}

/// The number after `key` in `text` (-1 when absent).
double numberAfter(const std::string& text, const std::string& key) {
  const size_t at = text.find(key);
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size()));
}

TEST(ObjectTrainCli, TrainsOnSyntheticCrops) {
  const TempDir d("cli_object_train_TrainsOnSyntheticCrops");
  writeCrops(d / "p", 0, 24, 1);
  writeCrops(d / "v/a", 1, 12, 2);
  writeCrops(d / "v/b", 1, 12, 3);
  const CliRun r = runShell(d, trainCmd("--person p --vehicle v --output m/object.model --folds 4 --group-size 4"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("48 crops (person 24, vehicle 24) from 3 folders, 12 groups of <= 4"), std::string::npos) << r.out;
  EXPECT_GT(numberAfter(r.out, "cross-validation accuracy "), 0.9) << r.out;
  EXPECT_NE(r.out.find("confusion"), std::string::npos);
  EXPECT_NE(r.out.find("vehicle/a"), std::string::npos) << r.out;  // held-out folder lines
  EXPECT_NE(r.out.find("vehicle, folders held out: accuracy"), std::string::npos) << r.out;
  const std::string model = slurp(d / "m/object.model");
  EXPECT_EQ(model.rfind("terramap-object-model 1\n", 0), 0u);
  EXPECT_NE(model.find("classes 0 1\n"), std::string::npos);
  const std::string yaml = slurp(d / "m/object.model.params.yaml");
  EXPECT_NE(yaml.find("command: object-train"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("cv_accuracy: "), std::string::npos) << yaml;
  // The same crops and seed give the same model.
  const CliRun again = runShell(d, trainCmd("--person p --vehicle v --output m/again.model --folds 4 --group-size 4 --no-holdout"));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(slurp(d / "m/again.model"), model);
  EXPECT_EQ(again.out.find("held out"), std::string::npos) << again.out;
}

TEST(ObjectTrainCli, UnreadableImageNamesTheFile) {
  const TempDir d("cli_object_train_UnreadableImage");
  writeCrops(d / "p", 0, 6, 1);
  writeCrops(d / "v", 1, 6, 2);
  std::ofstream(d / "v/broken.png") << "not a png";
  const CliRun r = runShell(d, trainCmd("--person p --vehicle v --output object.model"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("broken.png"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  expectNoModel(d, "object.model");
}

TEST(ObjectTrainCli, EmptyOrMissingFolder) {
  const TempDir d("cli_object_train_EmptyFolder");
  writeCrops(d / "p", 0, 6, 1);
  fs::create_directories(d / "v/sub");
  std::ofstream(d / "v/readme.txt") << "no crops here";
  CliRun r = runShell(d, trainCmd("--person p --vehicle v --output object.model"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("no crop images"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("v"), std::string::npos) << r.err;
  expectNoModel(d, "object.model");
  r = runShell(d, trainCmd("--person p --vehicle nowhere --output object.model"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  expectNoModel(d, "object.model");
}

TEST(ObjectTrainCli, MissingOrBadFlags) {
  const TempDir d("cli_object_train_MissingFlag");
  writeCrops(d / "p", 0, 4, 1);
  writeCrops(d / "v", 1, 4, 2);
  CliRun r = runShell(d, trainCmd("--person p --output object.model"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--vehicle is required"), std::string::npos) << r.err;
  r = runShell(d, trainCmd("--person p --vehicle v"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--output is required"), std::string::npos) << r.err;
  r = runShell(d, trainCmd("--person p --vehicle v --output object.model --folds 1"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("folds"), std::string::npos) << r.err;
  r = runShell(d, trainCmd("--person p --vehicle v --output object.model --group-size 0"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--group-size"), std::string::npos) << r.err;
  expectNoModel(d, "object.model");
}

// A subset of the shared crops: the first 60 persons and 40 vehicles from each of two source
// folders (GTI_Far, KITTI_extracted), 5 grouped folds, groups of 10. Measured (2026-12-17):
// CV accuracy 0.9500 (C 1, gamma 0.003), vehicles with their folder held out 0.8625 (GTI_Far
// 0.975, KITTI 0.75); the bounds leave room for libsvm / OpenCV resize differences.
TEST(ObjectTrainCli, SharedCropsSubset) {
  TERRAMAP_REQUIRE_SHARED(crops, "object_crops/person");
  const TempDir d("cli_object_train_SharedCropsSubset");
  const fs::path root = fs::path(crops).parent_path();
  auto link = [&](const std::string& from, const std::string& to, size_t n) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(root / from)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    fs::create_directories(d / to);
    for (size_t k = 0; k < std::min(n, files.size()); ++k) fs::create_symlink(files[k], fs::path(d / to) / files[k].filename());
  };
  link("person", "p", 60);
  link("vehicle/GTI_Far", "v/GTI_Far", 40);
  link("vehicle/KITTI_extracted", "v/KITTI_extracted", 40);
  const CliRun r = runShell(d, trainCmd("--person p --vehicle v --output object.model --folds 5 --group-size 10"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("140 crops (person 60, vehicle 80) from 3 folders"), std::string::npos) << r.out;
  EXPECT_GT(numberAfter(r.out, "cross-validation accuracy "), 0.9) << r.out;
  EXPECT_GT(numberAfter(r.out, "vehicle, folders held out: accuracy "), 0.7) << r.out;
  EXPECT_TRUE(fs::exists(d / "object.model"));
}

}  // namespace
}  // namespace terramap::testing
