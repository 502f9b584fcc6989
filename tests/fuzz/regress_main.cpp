// test_fuzz_regress: the libFuzzer harnesses (fuzz_*.cpp, compiled here without libFuzzer, each
// LLVMFuzzerTestOneInput renamed to terramap_fuzz_<name> by tests/CMakeLists.txt) replayed on
//   tests/fuzz/seeds/<harness>/*      valid inputs: each must be accepted by its reader;
//   tests/fuzz/regress/<kind>/*       inputs that once crashed or escaped: each must give a
//                                     terramap::Error or a result, never another exception.
// Kinds: cloud (harness by extension: .pcd .ply .bin .label), image (.png; .jpg / .jpeg; else by
// the file's signature), calib_yaml, calib_kitti, ground_model, visual_model, ovo_models, tum, mesh,
// report_json, report_csv, kitti_poses, las, camera_json, redwood_log, rgbd_lists, pipeline_yaml, video_header, rosbag1, pointcloud2, mcap, ros2_metadata, ros_messages, db3, laz, or another harness name. An empty or absent folder is
// fine; a file no harness takes is a failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <typeinfo>
#include <vector>

#include "fuzz/fuzz_util.hpp"

#define TERRAMAP_FUZZ_HARNESSES(X) \
  X(bin) X(label) X(pcd) X(ply) X(calib_yaml) X(calib_kitti) X(png) X(jpeg) X(ground_model) X(visual_model) X(tum) \
      X(mesh) X(report_json) X(report_csv) X(kitti_poses) X(las) X(camera_json) X(redwood_log) X(rgbd_lists) \
      X(pipeline_yaml) X(video_header) X(ovo_models) X(rosbag1) X(pointcloud2) X(mcap) X(ros2_metadata) X(ros_messages) X(db3) X(laz)

#define TERRAMAP_FUZZ_DECLARE(n) extern "C" int terramap_fuzz_##n(const uint8_t* data, size_t size);
TERRAMAP_FUZZ_HARNESSES(TERRAMAP_FUZZ_DECLARE)

namespace {

namespace fs = std::filesystem;
using Entry = int (*)(const uint8_t*, size_t);

const std::map<std::string, Entry>& harnesses() {
#define TERRAMAP_FUZZ_ENTRY(n) {#n, &terramap_fuzz_##n},
  static const std::map<std::string, Entry> h = {TERRAMAP_FUZZ_HARNESSES(TERRAMAP_FUZZ_ENTRY)};
#undef TERRAMAP_FUZZ_ENTRY
  return h;
}

const fs::path kFuzzDir = fs::path(TERRAMAP_SOURCE_DIR) / "tests" / "fuzz";

std::vector<uint8_t> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string lowerExt(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

bool skipped(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.empty() || n[0] == '.' || n.rfind("README", 0) == 0;
}

/// The harness a file of tests/fuzz/regress/<kind>/ goes to; nullopt when none.
std::optional<std::string> harnessFor(const std::string& kind, const fs::path& file) {
  if (harnesses().count(kind)) return kind;
  const std::string ext = lowerExt(file);
  if (kind == "cloud") {
    if (ext == ".pcd" || ext == ".ply" || ext == ".bin" || ext == ".label") return ext.substr(1);
    return std::nullopt;
  }
  if (kind == "image") {
    if (ext == ".png") return std::string("png");
    if (ext == ".jpg" || ext == ".jpeg") return std::string("jpeg");
    const std::vector<uint8_t> b = slurp(file);
    return std::string(b.size() >= 4 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G' ? "png" : "jpeg");
  }
  return std::nullopt;
}

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !skipped(e.path())) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// Runs the harness on the file; a failure (naming the file) for any escaping exception.
/// Returns true when nothing escaped.
bool replay(const std::string& harness, const fs::path& file) {
  const std::vector<uint8_t> bytes = slurp(file);
  terramap::fuzz::g_last_outcome = terramap::fuzz::Outcome::kNone;
  try {
    harnesses().at(harness)(bytes.data(), bytes.size());
    return true;
  } catch (const std::exception& e) {
    ADD_FAILURE() << file.string() << " (fuzz_" << harness << "): escaped " << typeid(e).name() << ": " << e.what();
  } catch (...) {
    ADD_FAILURE() << file.string() << " (fuzz_" << harness << "): escaped a non-std exception";
  }
  return false;
}

std::vector<std::string> harnessNames() {
  std::vector<std::string> n;
  for (const auto& [name, entry] : harnesses()) n.push_back(name);
  return n;
}

class FuzzHarness : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzHarness, SeedsAreAccepted) {
  const std::vector<fs::path> seeds = filesIn(kFuzzDir / "seeds" / GetParam());
  ASSERT_FALSE(seeds.empty()) << "no committed seed in tests/fuzz/seeds/" << GetParam();
  for (const fs::path& s : seeds) {
    if (!replay(GetParam(), s)) continue;
    EXPECT_EQ(terramap::fuzz::g_last_outcome, terramap::fuzz::Outcome::kAccepted)
        << s.string() << ": a seed must be a valid input; rejected with: " << terramap::fuzz::g_last_error;
  }
}

TEST_P(FuzzHarness, RegressionInputsGiveTerramapErrorsOnly) {
  const fs::path root = kFuzzDir / "regress";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return;
  size_t n = 0;
  for (const auto& k : fs::directory_iterator(root)) {
    if (!k.is_directory()) continue;
    for (const fs::path& f : filesIn(k.path())) {
      if (harnessFor(k.path().filename().string(), f) != GetParam()) continue;
      ++n;
      if (replay(GetParam(), f)) {
        EXPECT_NE(terramap::fuzz::g_last_outcome, terramap::fuzz::Outcome::kNone) << f.string() << ": no reader ran";
      }
    }
  }
  RecordProperty("inputs", int(n));
}

INSTANTIATE_TEST_SUITE_P(All, FuzzHarness, ::testing::ValuesIn(harnessNames()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(FuzzRegress, EveryRegressionFileHasAHarness) {
  std::error_code ec;
  const fs::path root = kFuzzDir / "regress";
  if (!fs::is_directory(root, ec)) return;
  for (const auto& k : fs::directory_iterator(root)) {
    if (!k.is_directory()) {
      EXPECT_TRUE(skipped(k.path())) << k.path().string() << ": regression inputs go in regress/<kind>/";
      continue;
    }
    for (const fs::path& f : filesIn(k.path()))
      EXPECT_TRUE(harnessFor(k.path().filename().string(), f).has_value())
          << f.string() << ": no harness for kind '" << k.path().filename().string() << "' and this extension";
  }
}

TEST(FuzzRegress, EverySeedFolderAndHarnessSourceIsKnown) {
  for (const auto& e : fs::directory_iterator(kFuzzDir / "seeds"))
    EXPECT_TRUE(harnesses().count(e.path().filename().string())) << e.path().string() << ": no such harness";
  size_t sources = 0;
  for (const auto& e : fs::directory_iterator(kFuzzDir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fuzz_", 0) != 0 || e.path().extension() != ".cpp") continue;
    ++sources;
    EXPECT_TRUE(harnesses().count(e.path().stem().string().substr(5)))
        << n << ": add it to TERRAMAP_FUZZ_HARNESSES in regress_main.cpp";
  }
  EXPECT_EQ(sources, harnesses().size());
}

}  // namespace
