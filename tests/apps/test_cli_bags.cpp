// Bags as a user points terramap at them (issue 25): fixtures written by others' code
// (scripts/bag-fixtures: Debian's python3-rosbag; scripts/bag-fixtures-ros2: the npm registry's
// @mcap/core and @foxglove/rosmsg2-serialization, Python's sqlite3) from the shared recordings,
// read by ground, online, rgbd-map and observe and compared, byte for byte, with the same commands
// over the folders they came from; and every kind of bad bag input, each one line naming the bag,
// a non-zero exit and no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = TERRAMAP_EXE;
const std::string kShared = TERRAMAP_SHARED_DATA;
const std::string kSeedBag = TERRAMAP_SOURCE_DIR "/tests/fuzz/seeds/rosbag1/two.bag";

/// The fixtures folder (scripts/test writes it: scripts/bag-fixtures BUILD/bag-fixtures).
std::string fixtures() {
  const char* e = std::getenv("TERRAMAP_BAG_FIXTURES");
  return e && *e ? e : TERRAMAP_BINARY_DIR "/bag-fixtures";
}

void writeRaw(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

bool haveFixture(const std::string& name) { return fs::exists(fs::path(fixtures()) / name); }

CliRun tm(const TempDir& d, const std::string& args) { return runShell(d, "'" + kExe + "' " + args); }

/// ground over the .bin files of the shared KITTI scans, in `out`.
void groundBins(const TempDir& d, const std::string& out) {
  const CliRun r = tm(d, "ground '" + kShared + "/kitti_odometry_00/velodyne' --output '" + out + "/{stem}.label'");
  ASSERT_EQ(r.code, 0) << r.err;
}

std::vector<std::string> labelFiles(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".label") v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(CliBags, GroundOverEachBagFormatEqualsTheBinFilesByteForByte) {
  if (!fs::exists(kShared + "/kitti_odometry_00/velodyne")) GTEST_SKIP() << "no shared KITTI scans in " << kShared;
  if (!haveFixture("kitti_none.bag")) GTEST_SKIP() << "no bag fixtures in " << fixtures() << " (scripts/bag-fixtures)";
  const TempDir d("cli_bags_ground");
  groundBins(d, "bin");
  const std::vector<std::string> bins = labelFiles(d.path() / "bin");
  ASSERT_EQ(bins.size(), 9u);
  // ROS 1 (none, bz2, lz4; scripts/bag-fixtures) and ROS 2 (.mcap none / zstd / lz4, and the bag
  // folders over sqlite3 and mcap storage; scripts/bag-fixtures-ros2).
  const std::vector<std::string> ros2 = {"kitti_none.mcap", "kitti_zstd.mcap", "kitti_lz4.mcap", "kitti_db3", "kitti_mcap"};
  for (const std::string& b : ros2)
    if (!haveFixture(b)) GTEST_SKIP() << "no ROS 2 fixture " << b << " in " << fixtures() << " (scripts/bag-fixtures-ros2)";
  std::vector<std::string> bags = {"kitti_none.bag", "kitti_bz2.bag", "kitti_lz4.bag"};
  bags.insert(bags.end(), ros2.begin(), ros2.end());
  for (const std::string& b : bags) {
    const std::string out = fs::path(b).stem().string() + (fs::path(b).has_extension() ? "_" + fs::path(b).extension().string().substr(1) : "");
    const CliRun r = tm(d, "ground '" + fixtures() + "/" + b + "' --topic /velodyne_points --output '" + out +
                               "/{index}.label' --jobs 2");
    ASSERT_EQ(r.code, 0) << b << ": " << r.err;
    EXPECT_NE(r.out.find("batch of 9 messages of topic /velodyne_points in "), std::string::npos) << r.out;
    for (size_t i = 0; i < bins.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.label", i);
      const std::string got = slurp((d.path() / out / name).string()), want = slurp((d.path() / "bin" / bins[i]).string());
      EXPECT_FALSE(got.empty()) << b << " " << name;
      EXPECT_TRUE(got == want) << b << ": message " << i << " differs from " << bins[i];
    }
    // Its params.yaml names the bag, the topic, the message and its header stamp.
    const std::string y = slurp((d.path() / out / "000003.label.params.yaml").string());
    EXPECT_NE(y.find("topic: /velodyne_points"), std::string::npos) << y;
    EXPECT_NE(y.find("message: 3"), std::string::npos) << y;
    EXPECT_NE(y.find("stamp_ns: 1700000000300000000"), std::string::npos) << y;
  }
}

TEST(CliBags, GroundBatchShardsResumesAndNamesByStamp) {
  if (!haveFixture("kitti_lz4.bag")) GTEST_SKIP() << "no bag fixtures in " << fixtures() << " (scripts/bag-fixtures)";
  const TempDir d("cli_bags_batch");
  const std::string bag = "'" + fixtures() + "/kitti_lz4.bag' --topic /velodyne_points --output 'st/{stamp}.pcd'";
  CliRun r = tm(d, "ground " + bag + " --shard 1/2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(": 5 run (5 ok, 0 failed), 0 already done, shard 1/2"), std::string::npos) << r.out;
  r = tm(d, "ground " + bag);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(": 4 run (4 ok, 0 failed), 5 already done, shard 1/1"), std::string::npos) << r.out;
  // Named by the header stamps in ns (the fixture's: 1.7e9 s + 0.1 s a scan).
  EXPECT_TRUE(fs::exists(d.path() / "st/1700000000000000000.pcd"));
  EXPECT_TRUE(fs::exists(d.path() / "st/1700000000800000000.pcd"));
  EXPECT_NE(slurp((d.path() / "st/1700000000000000000.pcd").string()).find("FIELDS x y z intensity label"), std::string::npos);
  r = tm(d, "ground " + bag);
  EXPECT_NE(r.out.find(": 0 run (0 ok, 0 failed), 9 already done"), std::string::npos) << r.out;
  // One message alone.
  r = tm(d, "ground '" + fixtures() + "/kitti_lz4.bag' --topic /velodyne_points --message 8 --output one.label");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(fs::file_size(d.path() / "one.label") % 4, 0u);
}

TEST(CliBags, OnlineRgbdMapAndObserveOverBagsEqualTheFolders) {
  if (!haveFixture("kitti_raw.bag") || !haveFixture("icl.bag") || !haveFixture("vtest.bag"))
    GTEST_SKIP() << "no bag fixtures in " << fixtures() << " (scripts/bag-fixtures)";
  if (!fs::exists(kShared + "/kitti_raw_0926") || !fs::exists(kShared + "/icl_livingroom1"))
    GTEST_SKIP() << "no shared kitti_raw_0926 / icl_livingroom1 in " << kShared;
  const TempDir d("cli_bags_camera");
  const std::string f = fixtures();
  // online: the bag holds frames 0-9 of kitti_raw_0926 (PNG bytes as CompressedImage, each image
  // 12 ms after its scan).
  CliRun r = tm(d, "online --sequence '" + kShared + "/kitti_raw_0926' --max-frames 10 --output-dir on_seq");
  ASSERT_EQ(r.code, 0) << r.err;
  r = tm(d, "online --bag '" + f + "/kitti_raw.bag' --image-topic /kitti/camera_color_left/image_raw/compressed "
            "--scan-topic /kitti/velo/pointcloud --calib '" + kShared + "/kitti_raw_0926/calib.txt' --output-dir on_bag");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* m : {"masks/000000.png", "masks/000004.png", "masks/000009.png"})
    EXPECT_TRUE(slurp((d.path() / "on_seq" / m).string()) == slurp((d.path() / "on_bag" / m).string())) << m;
  const auto columns = [](const std::string& csv) {  // frames.csv without its timing column (ms)
    std::string out;
    for (const std::string& line : split(csv, '\n')) {
      std::vector<std::string> c = split(line, ',');
      if (c.size() > 16) c.erase(c.begin() + 16);
      for (const std::string& x : c) out += x + ",";
      out += "\n";
    }
    return out;
  };
  EXPECT_EQ(columns(slurp((d.path() / "on_seq/frames.csv").string())), columns(slurp((d.path() / "on_bag/frames.csv").string())));
  EXPECT_NE(slurp((d.path() / "on_bag/params.yaml").string()).find("scan_topic: /kitti/velo/pointcloud"), std::string::npos);
  // The calibration the bag records (CameraInfo: P2, R0_rect; /tf_static: Tr_velo_to_cam through
  // base_link) instead of calib.txt: the same masks.
  r = tm(d, "online --bag '" + f + "/kitti_raw.bag' --image-topic /kitti/camera_color_left/image_raw/compressed "
            "--scan-topic /kitti/velo/pointcloud --camera-info-topic /kitti/camera_color_left/camera_info --output-dir on_ci");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* m : {"masks/000000.png", "masks/000004.png", "masks/000009.png"})
    EXPECT_TRUE(slurp((d.path() / "on_seq" / m).string()) == slurp((d.path() / "on_ci" / m).string())) << m;
  EXPECT_NE(slurp((d.path() / "on_ci/params.yaml").string()).find("calibration: camera info /kitti/camera_color_left/camera_info + /tf_static"),
            std::string::npos);
  // A transform topic that does not connect the two frames: one line naming the frames.
  r = tm(d, "online --bag '" + f + "/kitti_raw.bag' --image-topic /kitti/camera_color_left/image_raw/compressed "
            "--scan-topic /kitti/velo/pointcloud --camera-info-topic /kitti/camera_color_left/camera_info --tf-topic /kitti/velo/pointcloud "
            "--output-dir on_bad");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(lastLine(r.err).find("topic /kitti/velo/pointcloud (--tf-topic) is sensor_msgs/PointCloud2, not tf2_msgs/TFMessage or tf/tfMessage"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.path() / "on_bad"));
  // rgbd-map: ICL frames 0-19, colour rgb8, depth 16UC1 5 ms later, a CameraInfo. The same
  // poses as the folder; the bag's header stamps in the trajectory.
  r = tm(d, "rgbd-map --sequence '" + kShared + "/icl_livingroom1/sequence' --max-frames 20 --output-dir rg_seq");
  ASSERT_EQ(r.code, 0) << r.err;
  r = tm(d, "rgbd-map --bag '" + f + "/icl.bag' --color-topic /camera/rgb/image_raw --depth-topic /camera/depth/image_raw "
            "--camera-info-topic /camera/rgb/camera_info --output-dir rg_bag");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("rgbd-map: 20 frames (bag layout)"), std::string::npos) << r.out;
  const std::vector<std::string> a = split(slurp((d.path() / "rg_seq/trajectory.txt").string()), '\n'),
                                 b = split(slurp((d.path() / "rg_bag/trajectory.txt").string()), '\n');
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 2; i < a.size(); ++i) {
    if (a[i].empty()) continue;
    EXPECT_EQ(a[i].substr(a[i].find(' ')), b[i].substr(b[i].find(' '))) << "pose " << i - 2;
  }
  EXPECT_EQ(b[3].rfind("1700000000.033333 ", 0), 0u) << b[3];
  EXPECT_NE(slurp((d.path() / "rg_bag/summary.json").string()).find("\"source\": \"camera info topic /camera/rgb/camera_info\""),
            std::string::npos);
  // The header stamps let traj-eval match the bag's trajectory with truth at the bag's stamps
  // (icl_groundtruth.txt: the rgbd5 truth in TUM form): the ATE of the folder's run against its .log.
  if (haveFixture("icl_groundtruth.txt")) {
    r = tm(d, "traj-eval --est rg_bag/trajectory.txt --ref '" + f + "/icl_groundtruth.txt' --json ate_bag.json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("5 pairs matched by stamp"), std::string::npos) << r.out;
    r = tm(d, "traj-eval --est rg_seq/trajectory.txt --ref '" + kShared + "/icl_livingroom1/rgbd5/trajectory.log' --json ate_seq.json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rmse = [&](const char* j) {
      const std::string t = slurp((d.path() / j).string());
      const size_t at = t.find("\"rmse_m\"");
      return at == std::string::npos ? std::string("none") : t.substr(at, 30);
    };
    EXPECT_EQ(rmse("ate_bag.json"), rmse("ate_seq.json"));
    EXPECT_NE(rmse("ate_bag.json"), "none");
  }
  // observe: 80 vtest frames as CompressedImage JPEG, and the same JPEG files as a folder.
  r = tm(d, "observe --frames '" + f + "/vtest_frames' --output-dir ob_dir");
  ASSERT_EQ(r.code, 0) << r.err;
  r = tm(d, "observe --bag '" + f + "/vtest.bag' --image-topic /camera/image/compressed --output-dir ob_bag");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* m : {"terrain.png", "paths.png", "tracks.csv", "terrain.model"})
    EXPECT_TRUE(slurp((d.path() / "ob_dir" / m).string()) == slurp((d.path() / "ob_bag" / m).string())) << m;
  // The ROS 2 ICL bags (frames 0-9, sqlite3 and mcap storage): the same poses as the folder's first 10.
  if (!haveFixture("icl_db3") || !haveFixture("icl_mcap"))
    GTEST_SKIP() << "no ROS 2 ICL fixtures (icl_db3, icl_mcap) in " << fixtures() << " (scripts/bag-fixtures-ros2)";
  {
    r = tm(d, "rgbd-map --sequence '" + kShared + "/icl_livingroom1/sequence' --max-frames 10 --output-dir rg_seq10");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<std::string> a10 = split(slurp((d.path() / "rg_seq10/trajectory.txt").string()), '\n');
    for (const char* b : {"icl_db3", "icl_mcap"}) {
      r = tm(d, "rgbd-map --bag '" + f + "/" + b + "' --color-topic /camera/rgb/image_raw --depth-topic /camera/depth/image_raw "
                "--camera-info-topic /camera/rgb/camera_info --output-dir rg_" + b);
      ASSERT_EQ(r.code, 0) << b << ": " << r.err;
      const std::vector<std::string> c = split(slurp((d.path() / ("rg_" + std::string(b)) / "trajectory.txt").string()), '\n');
      ASSERT_EQ(a10.size(), c.size()) << b;
      for (size_t i = 2; i < c.size(); ++i) {
        if (c[i].empty()) continue;
        EXPECT_EQ(a10[i].substr(a10[i].find(' ')), c[i].substr(c[i].find(' '))) << b << " pose " << i - 2;
      }
    }
  }
}

TEST(CliBags, RunPipelineOverTheMessagesOfABagTopic) {
  const TempDir d("cli_bags_run");
  // A bag item's variables, checked by --dry-run on the seed bag (nothing is read but its index).
  writeRaw(d / "p.yaml", "terramap_pipeline: 1\nitems: {scan: {bag: '" + kSeedBag + "', topic: /velodyne_points}}\n"
                          "output_dir: out\nstages:\n  - ground: {input: \"{bag}\", topic: \"{topic}\", message: \"{message}\", "
                          "output: \"{index}.label\"}\n");
  CliRun r = tm(d, "run p.yaml --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("000003: terramap ground '" + kSeedBag + "' '--topic=/velodyne_points' '--message=3' '--output=000003.label'"),
            std::string::npos) << r.out;
  // Bad bag items: an unknown key, no topic, an absent topic; one line naming the pipeline file.
  writeRaw(d / "k.yaml", "terramap_pipeline: 1\nitems: {scan: {bag: x.bag, topics: /a}}\noutput_dir: out\nstages:\n  - ground: {input: \"{bag}\", output: a.label}\n");
  r = tm(d, "run k.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(lastLine(r.err).find("k.yaml: line 2: unknown key 'topics' in items: scan (a bag item: {bag: FILE, topic: T})"), std::string::npos) << r.err;
  writeRaw(d / "t.yaml", "terramap_pipeline: 1\nitems: {scan: {bag: '" + kSeedBag + "', topic: /nope}}\noutput_dir: out\nstages:\n  - ground: {input: \"{bag}\", output: \"{index}.label\"}\n");
  r = tm(d, "run t.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(lastLine(r.err).find("two.bag: no topic '/nope' (items: scan) in the bag"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.path() / "out"));
  if (!haveFixture("kitti_lz4.bag")) GTEST_SKIP() << "no bag fixtures in " << fixtures() << " (scripts/bag-fixtures)";
  // The fixture: one item a scan, named by its header stamp; the labels those of ground --message.
  writeRaw(d / "s.yaml", "terramap_pipeline: 1\nitems: {scan: {bag: '" + fixtures() + "/kitti_lz4.bag', topic: /velodyne_points}}\n"
                          "output_dir: out\nstages:\n  - ground: {input: \"{bag}\", topic: \"{topic}\", message: \"{message}\", "
                          "output: \"{stamp}.label\"}\n");
  r = tm(d, "run s.yaml --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("run: 9 items (scan), 1 stages each: 9 run (9 ok, 0 failed)"), std::string::npos) << r.out;
  r = tm(d, "ground '" + fixtures() + "/kitti_lz4.bag' --topic /velodyne_points --message 3 --output m3.label");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(slurp((d.path() / "out/1700000000300000000.label").string()) == slurp((d.path() / "m3.label").string()));
  EXPECT_NE(slurp((d.path() / "out/run.yaml").string()).find("scan: {bag: "), std::string::npos);
}

void expectOneLineFailure(const CliRun& r, int code, const std::string& want, const TempDir& d) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_EQ(count(r.err, "\n"), 1u) << r.err;  // one line
  EXPECT_NE(lastLine(r.err).find(want), std::string::npos) << "no '" << want << "' in: " << r.err;
  for (const char* o : {"out", "x.label", "o"}) EXPECT_FALSE(fs::exists(d.path() / o)) << o << " left behind";
}

TEST(CliBags, BadBagInputIsOneLineNamingTheBagTopicAndMessage) {
  const TempDir d("cli_bags_bad");
  const std::string bag = "'" + kSeedBag + "'";
  // The seed bag: /velodyne_points (PointCloud2) and /camera/image (Image), 4 messages each, whose
  // payloads are a few bytes (not real messages).
  expectOneLineFailure(tm(d, "ground " + bag + " --output x.label"), 2,
                       "is a bag: give --topic T, its sensor_msgs/PointCloud2 topic (it has /velodyne_points)", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /camera/image --output x.label"), 1,
                       "two.bag: topic /camera/image (--topic) is sensor_msgs/Image, not sensor_msgs/PointCloud2", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /nope --output x.label"), 1,
                       "two.bag: no topic '/nope' (--topic) in the bag; its topics: /camera/image /velodyne_points", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --output x.label"), 2,
                       "has 4 messages: --output must hold {index} or {stamp}", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --message 9 --output x.label"), 1,
                       "two.bag: topic /velodyne_points has 4 messages, no message 9", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --message 1 --output x.label"), 1,
                       "two.bag: topic /velodyne_points message 1: PointCloud2: the message ends inside its header", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --output 'o/{index}-{frame}.label'"), 2,
                       "has a '{' or '}' that is not part of {index}", d);
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --message 1 --output 'o/{index}.label'"), 2,
                       "--message N writes one output", d);
  // {stamp} reads each message's header: a message too short for one is named.
  expectOneLineFailure(tm(d, "ground " + bag + " --topic /velodyne_points --output 'o/{stamp}.label'"), 1,
                       "two.bag: topic /velodyne_points message 0: message: the message ends inside its header", d);
  // A batch over the bag: each bad message fails alone, named in the summary.
  CliRun r = tm(d, "ground " + bag + " --topic /velodyne_points --output 'o/{index}.label'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("4 run (0 ok, 4 failed)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d.path() / "o/000000.label"));
  fs::remove_all(d.path() / "o");
  // The camera commands.
  expectOneLineFailure(tm(d, "online --bag " + bag + " --image-topic /camera/image --scan-topic /velodyne_points --output-dir out"), 2,
                       "--bag needs one of --calib C", d);
  expectOneLineFailure(tm(d, "online --bag " + bag + " --image-topic /camera/image --scan-topic /velodyne_points --calib c.yaml "
                             "--camera-info-topic /i --output-dir out"), 2, "--bag needs one of --calib C", d);
  expectOneLineFailure(tm(d, "online --bag " + bag + " --image-topic /camera/image --scan-topic /velodyne_points --calib c.yaml "
                             "--tf-topic /tf --output-dir out"), 2, "--tf-topic is for --bag with --camera-info-topic", d);
  expectOneLineFailure(tm(d, "online --bag " + bag + " --image-topic /camera/image --calib c.yaml --output-dir out"), 2,
                       "--bag needs --scan-topic", d);
  expectOneLineFailure(tm(d, "rgbd-map --bag " + bag + " --color-topic /camera/image --output-dir out"), 2,
                       "--bag needs --depth-topic", d);
  expectOneLineFailure(tm(d, "observe --frames f --image-topic /camera/image --output-dir out"), 2, "--image-topic is for --bag", d);
  expectOneLineFailure(tm(d, "observe --bag " + bag + " --image-topic /velodyne_points --output-dir out"), 1,
                       "two.bag: topic /velodyne_points (the image topic) is sensor_msgs/PointCloud2, not sensor_msgs/Image or "
                       "sensor_msgs/CompressedImage", d);
  expectOneLineFailure(tm(d, "observe --bag " + bag + " --image-topic /camera/image --output-dir out"), 1,
                       "two.bag: topic /camera/image message 0: Image: the message ends inside its header", d);
  expectOneLineFailure(tm(d, "rgbd-map --bag " + bag + " --color-topic /camera/image --depth-topic /camera/image --output-dir out"), 1,
                       "topic /camera/image given as the image topic and as its partner", d);
  expectOneLineFailure(tm(d, "rgbd-map --bag " + bag + " --color-topic /camera/image --depth-topic /d --max-dt 0 --output-dir out"), 2,
                       "--max-dt: max_dt must be in (0, 10] s", d);
  // Not a bag at all, and a truncated one.
  writeRaw(d / "not.bag", "#ROSBAG V1.2\nxx");
  expectOneLineFailure(tm(d, "ground not.bag --topic /velodyne_points --output x.label"), 1, "not.bag: not a bag", d);
  const std::string whole = slurp(kSeedBag);
  writeRaw(d / "cut.bag", whole.substr(0, whole.size() / 2));
  expectOneLineFailure(tm(d, "observe --bag cut.bag --image-topic /camera/image --output-dir out"), 1, "cut.bag: ", d);
}

}  // namespace
}  // namespace terramap::testing
