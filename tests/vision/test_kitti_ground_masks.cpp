// selfsup's first-frame ground mask on real images (issue 8 part 6): the three shared KITTI
// object frames against the ground masks drawn by hand for this project
// (data/kitti_object/ground_polygons_*.txt, rasterised to ground_truth_*.png). Also the masks
// drawn for frames of the KITTI raw traverse (issue 21, data/kitti_raw_0926/): each PNG is its
// polygons.
#include <gtest/gtest.h>

#include <cstdio>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

const char* const kFrames[] = {"000000", "000001", "000002"};

std::string truthPath(const std::string& frame) {
  return std::string(TERRAMAP_SOURCE_DIR) + "/data/kitti_object/ground_truth_" + frame + ".png";
}

/// The polygon file filled as bench/mask_eval.cpp does ("<value> <name> x,y ...", in order).
cv::Mat rasterise(const std::string& path, cv::Size size) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  std::string line;
  while (std::getline(in, line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    int value = 0;
    std::string name, xy;
    if (!(ls >> value >> name)) continue;
    std::vector<cv::Point> pts;
    while (ls >> xy) {
      const size_t c = xy.find(',');
      pts.emplace_back(std::stoi(xy.substr(0, c)), std::stoi(xy.substr(c + 1)));
    }
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(value));
  }
  return m;
}

TEST(KittiGroundMasks, TruthPngsAreTheirPolygons) {
  for (const char* f : kFrames) {
    const cv::Mat truth = cv::imread(truthPath(f), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(truth.empty()) << truthPath(f);
    ASSERT_EQ(truth.type(), CV_8UC1);
    const std::string polygons =
        std::string(TERRAMAP_SOURCE_DIR) + "/data/kitti_object/ground_polygons_" + f + ".txt";
    const cv::Mat drawn = rasterise(polygons, truth.size());
    EXPECT_EQ(cv::countNonZero(drawn != truth), 0) << f << ": redraw with terramap_mask_eval draw";
    // Plausible ground shares (a drawing slip, e.g. a polygon closed the wrong way, moves these).
    const double share = double(cv::countNonZero(truth > 127)) / double(truth.total());
    EXPECT_GT(share, 0.15) << f;
    EXPECT_LT(share, 0.45) << f;
  }
}

// The frames of ../shared/data/kitti_raw_0926 with a hand-drawn mask, and the ground share of
// each (the polygons' rasterised share, 255 pixels over all; a slip moves it).
struct RawFrame {
  const char* frame;
  double share;
};
const RawFrame kRawFrames[] = {{"000000", 0.1646}, {"000005", 0.1353}, {"000010", 0.1443},
                               {"000015", 0.1600}, {"000020", 0.1787}, {"000025", 0.1865},
                               {"000030", 0.1564}, {"000034", 0.1431}, {"000038", 0.1094}};

TEST(KittiRawGroundMasks, TruthPngsAreTheirPolygons) {
  const std::string dir = std::string(TERRAMAP_SOURCE_DIR) + "/data/kitti_raw_0926/";
  for (const RawFrame& f : kRawFrames) {
    const std::string png = dir + "ground_truth_" + f.frame + ".png";
    const cv::Mat truth = cv::imread(png, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(truth.empty()) << png;
    ASSERT_EQ(truth.type(), CV_8UC1) << png;
    EXPECT_EQ(truth.size(), cv::Size(1242, 375)) << png;
    EXPECT_EQ(cv::countNonZero((truth != 0) & (truth != 255)), 0) << png << ": only 0 and 255";
    const cv::Mat drawn = rasterise(dir + "ground_polygons_" + f.frame + ".txt", truth.size());
    EXPECT_EQ(cv::countNonZero(drawn != truth), 0) << f.frame << ": redraw with terramap_mask_eval draw";
    const double share = double(cv::countNonZero(truth == 255)) / double(truth.total());
    EXPECT_NEAR(share, f.share, 0.0001) << f.frame;
  }
}

struct FrameScore {
  double accuracy = 0, recall = 0;
  double non_ground_label_precision = 0;  ///< non-ground training pixels off the drawn ground
};

FrameScore runFrame(const std::string& dir, const std::string& frame) {
  const GroundModel gm =
      GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/vehicle.model"));
  const cv::Mat img = io::readColorImage(dir + "/image_2/" + frame + ".png");
  const CameraModel cam = io::readKittiCalib(dir + "/calib/" + frame + ".txt", img.cols, img.rows);
  const Scan scan = io::readScan(dir + "/velodyne/" + frame + ".bin");
  const SelfSupResult r = runSelfSupervised(scan, gm, cam, img, SelfSupParams{});
  FrameScore s;
  EXPECT_EQ(r.status, Status::kOk) << frame << ": " << r.message;
  if (r.status != Status::kOk) return s;
  const cv::Mat truth = cv::imread(truthPath(frame), cv::IMREAD_GRAYSCALE) > 127;
  const cv::Mat pred = r.mask > 127;
  EXPECT_EQ(truth.size(), pred.size()) << frame;
  if (truth.size() != pred.size()) return s;
  const double wrong = cv::countNonZero(pred != truth);
  s.accuracy = 1.0 - wrong / double(truth.total());
  s.recall = double(cv::countNonZero(pred & truth)) / double(cv::countNonZero(truth));
  size_t non = 0, non_ok = 0;
  for (const TrainingPixel& p : r.training.pixels)
    if (p.label < 0) {
      ++non;
      non_ok += truth.at<uint8_t>(p.v, p.u) == 0;
    }
  s.non_ground_label_precision = non ? double(non_ok) / double(non) : 0;
  return s;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// Measured (Release): accuracy 0.9625, 0.9681, 0.9501 (mean 0.9602); recall 0.9386, 0.9681,
// 0.8226; non-ground label precision 0.9965, 0.9889, 1.0000. Before the low-outlier
// check, class balance and T2 0.03 m: 0.9286, 0.9551, 0.9152 (mean 0.9330), recall 0.7222,
// 0.9845, 0.6177, label precision 0.8956, 0.9889, 0.9102.
TEST(KittiGroundMasks, SelfSupMaskAccuracyOnTheThreeObjectFrames) {
  TERRAMAP_REQUIRE_SHARED(dir, "kitti_object");
  for (const char* f : kFrames)
    for (const std::string sub : {"image_2/", "velodyne/", "calib/"}) {
      const char* ext = sub == "image_2/" ? ".png" : sub == "velodyne/" ? ".bin" : ".txt";
      const std::string p = dir + "/" + sub + f + ext;
      if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared data " << p << " is absent";
    }
  // Under AddressSanitizer one frame (the whole chain three times is too slow there).
  const std::vector<std::string> frames = kSanitized ? std::vector<std::string>{"000002"}
                                                     : std::vector<std::string>{kFrames[0], kFrames[1], kFrames[2]};
  double sum = 0;
  for (const std::string& f : frames) {
    const FrameScore s = runFrame(dir, f);
    std::printf("kitti %s: mask accuracy %.4f, ground recall %.4f, non-ground label precision %.4f\n", f.c_str(),
                s.accuracy, s.recall, s.non_ground_label_precision);
    // Guards with a margin below what this build measures (the subsets the SVM trains on are
    // drawn by seed, and the figures move by about 0.01 with it).
    EXPECT_GE(s.accuracy, 0.94) << f;
    EXPECT_GE(s.recall, 0.80) << f;
    // The LIDAR stage's labels: was 0.8956 / 0.9102 on frames 000000 / 000002 (seeds metres
    // below the paving, before the low-outlier check).
    EXPECT_GE(s.non_ground_label_precision, 0.985) << f;
    sum += s.accuracy;
  }
  EXPECT_GE(sum / double(frames.size()), 0.95);
}

}  // namespace
}  // namespace terramap
