// Issue 22 (second hostile-input probe), the observe group: object-train's folder walk (link
// loops, one folder for two classes, crop sizes), observe's inputs (a FIFO, bad entries in a
// frame folder, damaged video and images, FFmpeg's log), size bombs (a small file declaring a huge
// image or video frame, a huge render, a PLY / PCD header of 200 000 properties) and the new
// object-eval command. Every test runs the executable terramapExe() names, so each can be run
// against the build before the fixes (TERRAMAP_TEST_EXE), where it fails.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "camera_test_util.hpp"
#include "cli_util.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

std::string exe() { return "'" + terramapExe() + "'"; }

/// Runs `script` as runShell does, in a forked child, and reports the peak resident memory (KB)
/// of the commands it ran (getrusage of the child's children): no earlier test's process counts.
CliRun runMeasured(const TempDir& d, const std::string& script, long& peak_kb) {
  const std::string rss = d / "cli.rss";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const CliRun r = runShell(d, script);
    {
      std::ofstream f(d / "cli.code");
      f << r.code;
      std::ofstream o(d / "cli.out2", std::ios::binary);
      o << r.out;
      std::ofstream e(d / "cli.err2", std::ios::binary);
      e << r.err;
    }
    struct rusage ru {};
    ::getrusage(RUSAGE_CHILDREN, &ru);
    std::ofstream(rss) << ru.ru_maxrss;
    ::_exit(0);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  CliRun r;
  const std::string code = slurp(d / "cli.code");
  r.code = code.empty() ? -1 : std::stoi(code);
  r.out = slurp(d / "cli.out2");
  r.err = slurp(d / "cli.err2");
  peak_kb = std::stol("0" + slurp(rss));
  for (const char* f : {"cli.code", "cli.out2", "cli.err2", "cli.rss"}) fs::remove(d / f);
  return r;
}

/// A textured BGR frame (PNG), different for each seed.
void writeFrame(const std::string& path, int w, int h, unsigned seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, cv::Scalar(40, 40, 40), cv::Scalar(220, 220, 220));
  io::writeImage(path, m);
}

/// A genuine PNG of 10000 x 10000 grey pixels (100 Mpx, at the pixel limit; about 100 KB of
/// file): decoded to colour it takes 400 MB.
void writeBombPng(const std::string& path) {
  io::writeImage(path, cv::Mat::zeros(10000, 10000, CV_8UC1));
}


/// A non-zero exit (not a timeout's), one error line `terramap CMD: ...` last on stderr holding
/// every one of `names`.
void expectOneError(const CliRun& r, const std::string& cmd, const std::vector<std::string>& names) {
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.code, 124) << "timed out (a hang)";
  EXPECT_NE(r.code, 137) << "killed after a timeout (a hang that ignores SIGTERM)";
  EXPECT_EQ(count(r.err, "terramap " + cmd + ": "), 1u) << r.err;
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind("terramap " + cmd + ": ", 0), 0u) << r.err;
  for (const std::string& n : names) EXPECT_NE(last.find(n), std::string::npos) << "no '" << n << "' in: " << r.err;
}

/// A small MJPEG AVI of a still textured scene with a moving box, `frames` frames.
bool writeVideo(const std::string& path, int frames, int w = 160, int h = 120) {
  cv::VideoWriter vw(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(w, h));
  if (!vw.isOpened()) return false;
  cv::RNG rng(7);
  cv::Mat bg(h, w, CV_8UC3);
  rng.fill(bg, cv::RNG::UNIFORM, cv::Scalar(60, 60, 60), cv::Scalar(200, 200, 200));
  cv::GaussianBlur(bg, bg, cv::Size(5, 5), 1.5);
  for (int k = 0; k < frames; ++k) {
    cv::Mat img = bg.clone();
    cv::rectangle(img, cv::Rect((k * 3) % w, h / 2, w / 10, h / 5), cv::Scalar(20, 20, 220), cv::FILLED);
    vw.write(img);
  }
  return true;
}

/// Overwrites 400 bytes of the entropy-coded data of the JPEG frames `which` (0-based, in file
/// order) of an MJPEG AVI (or of a JPEG file: frame 0) with noise (no 0xFF, so no marker).
void damageJpegData(const std::string& path, const std::vector<int>& which) {
  std::string b = slurp(path);
  std::mt19937 rng(3);
  int frame = 0;
  for (size_t at = b.find("\xff\xda"); at != std::string::npos; at = b.find("\xff\xda", at + 2), ++frame) {
    if (std::find(which.begin(), which.end(), frame) == which.end()) continue;
    for (size_t k = at + 200; k < at + 600 && k < b.size(); ++k) b[k] = char(rng() % 255);
  }
  std::ofstream(path, std::ios::binary) << b;
}

// ---- 6 ---------------------------------------------------------------------------------------

// Finding 6: "Hang: object-train follows symlinked folders. Two links a -> . and b -> . grow memory
// without bound (1.6 GB at 30 s). up -> .. counts every crop 41 times, with exit 0. SIGTERM is
// ignored during the walk."
TEST(Issue22Observe, Finding6ObjectTrainRefusesLinkLoops) {
  const TempDir d("h22obs_Finding6ObjectTrainRefusesLinkLoops");
  writeCrops(d / "p", 0, 10, 1);
  writeCrops(d / "v", 1, 10, 2);
  fs::create_directory_symlink(".", d / "p/a");
  fs::create_directory_symlink(".", d / "p/b");
  // The old walk never ended and ignored SIGTERM: timeout's SIGKILL 3 s later ends it.
  CliRun r = runShell(d, "timeout -k 3 15 " + exe() + " object-train --person p --vehicle v --output m.model --folds 3");
  expectOneError(r, "object-train", {"a loop"});
  EXPECT_TRUE(lastLine(r.err).find("p/a") != std::string::npos || lastLine(r.err).find("p/b") != std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(d / "m.model"));
  fs::remove(d / "p/a");
  fs::remove(d / "p/b");
  // A link to the folder above: the old walk took every crop of the parent (the vehicles too),
  // again and again, and exited 0.
  fs::create_directory_symlink("..", d / "p/up");
  r = runShell(d, "timeout -k 3 15 " + exe() + " object-train --person p --vehicle v --output m.model --folds 3");
  expectOneError(r, "object-train", {"p/up", "'..'", "a loop"});
  EXPECT_FALSE(fs::exists(d / "m.model"));
  // A link to a folder outside both class folders is followed, once.
  fs::remove(d / "p/up");
  writeCrops(d / "more", 0, 6, 3);
  fs::create_directory_symlink("../more", d / "p/more");
  fs::create_directory_symlink("../more", d / "p/more2");
  r = runShell(d, "timeout -k 3 30 " + exe() + " object-train --person p --vehicle v --output m.model --folds 3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("26 crops (person 16, vehicle 10)"), std::string::npos) << r.out;
}

// ---- 8 ---------------------------------------------------------------------------------------

// Finding 8: "Hang: observe --video on a FIFO blocks in open() forever, ignores SIGTERM, and
// leaves an empty output folder."
TEST(Issue22Observe, Finding8ObserveVideoFifoAndDevice) {
  const TempDir d("h22obs_Finding8ObserveVideoFifoAndDevice");
  ASSERT_EQ(::mkfifo((d / "cam.avi").c_str(), 0644), 0);
  CliRun r = runShell(d, "timeout -k 3 15 " + exe() + " observe --video cam.avi --output-dir out");
  expectOneError(r, "observe", {"cam.avi", "is a FIFO (named pipe)"});
  EXPECT_FALSE(fs::exists(d / "out")) << "an output folder was left behind";
  fs::create_symlink("/dev/zero", d / "zero.avi");
  r = runShell(d, "timeout -k 3 15 " + exe() + " observe --video zero.avi --output-dir out");
  expectOneError(r, "observe", {"zero.avi", "is a device"});
  EXPECT_FALSE(fs::exists(d / "out")) << "an output folder was left behind";
}

// ---- 10 --------------------------------------------------------------------------------------

// Finding 10: "A 389 KB PNG declaring 10000x10000 is decoded in full (852-878 MB) before its size
// is compared with the sequence's (online frame 0, rgbd-map, observe --frames). object-train
// accepts it as a crop. Read the declared size from the header first."
// The old reader decoded such a file to colour (400 MB) before comparing; these runs must stay
// far below that (a run on small frames takes about 80-150 MB).
constexpr long kBombPeakKb = 300 * 1024;

TEST(Issue22Observe, Finding10ObserveFramesBombRefusedOnHeader) {
  const TempDir d("h22obs_Finding10ObserveFramesBombRefusedOnHeader");
  fs::create_directories(d / "f");
  for (int k = 0; k < 4; ++k) writeFrame(d / ("f/" + std::to_string(k) + ".png"), 64, 48, unsigned(k));
  writeBombPng(d / "f/2.png");
  long peak = 0;
  const CliRun r = runMeasured(d, exe() + " observe --frames f --output-dir out", peak);
  expectOneError(r, "observe", {"f/2.png", "frame 2 is 10000x10000, frame 0 is 64x48"});
  EXPECT_LT(peak, kBombPeakKb) << "the 10000x10000 frame was decoded before its size was checked";
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Issue22Observe, Finding10OnlineBombRefusedOnHeader) {
  const TempDir d("h22obs_Finding10OnlineBombRefusedOnHeader");
  CliRun r = runShell(d, exe() + " simulate forest --frames 2 --seed 1 --output-dir seq");
  ASSERT_EQ(r.code, 0) << r.err;
  // Frame 0 against its calibration (calib.yaml: 640x480), frame 1 against frame 0.
  writeBombPng(d / "seq/image_2/000000.png");
  long peak = 0;
  r = runMeasured(d, exe() + " online --sequence seq --output-dir out", peak);
  expectOneError(r, "online", {"calib.yaml", "640x480", "10000x10000"});
  EXPECT_LT(peak, kBombPeakKb) << "frame 0 was decoded before its size was checked";
  EXPECT_FALSE(fs::exists(d / "out"));
}

// The same kind, beyond the commands the finding names: selfsup's image against its calibration.
TEST(Issue22Observe, Finding10SelfsupBombRefusedOnHeader) {
  const TempDir d("h22obs_Finding10SelfsupBombRefusedOnHeader");
  CliRun r = runShell(d, exe() + " simulate forest --frames 1 --seed 1 --output-dir seq");
  ASSERT_EQ(r.code, 0) << r.err;
  writeBombPng(d / "bomb.png");
  long peak = 0;
  r = runMeasured(d, exe() + " selfsup --scan seq/velodyne/000000.bin --image bomb.png --calib seq/calib.yaml --output-dir out",
                  peak);
  expectOneError(r, "selfsup", {"bomb.png", "10000x10000", "640x480"});
  EXPECT_LT(peak, kBombPeakKb) << "the image was decoded before its size was checked";
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Issue22Observe, Finding10RgbdMapBombRefusedOnHeader) {
  const TempDir d("h22obs_Finding10RgbdMapBombRefusedOnHeader");
  CliRun r = runShell(d, exe() + " simulate rgbd --frames 3 --seed 1 --output-dir seq");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> rgb;
  for (const auto& e : fs::directory_iterator(d / "seq/rgb")) rgb.push_back(e.path().string());
  std::sort(rgb.begin(), rgb.end());
  ASSERT_EQ(rgb.size(), 3u);
  writeBombPng(rgb[1]);
  long peak = 0;
  r = runMeasured(d, exe() + " rgbd-map --sequence seq --output-dir out", peak);
  expectOneError(r, "rgbd-map", {fs::path(rgb[1]).filename().string(), "frame 1", "10000x10000", "640x480"});
  EXPECT_LT(peak, kBombPeakKb) << "frame 1 was decoded before its size was checked";
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Issue22Observe, Finding10ObjectTrainCropLimit) {
  const TempDir d("h22obs_Finding10ObjectTrainCropLimit");
  writeCrops(d / "p", 0, 10, 1);
  writeCrops(d / "v", 1, 10, 2);
  writeBombPng(d / "p/huge.png");
  long peak = 0;
  const CliRun r =
      runMeasured(d, exe() + " object-train --person p --vehicle v --output m.model --folds 3", peak);
  expectOneError(r, "object-train", {"p/huge.png", "crop is 10000x10000", "crop limit of 16 Mpx"});
  EXPECT_LT(peak, kBombPeakKb) << "the crop was decoded before its size was checked";
  EXPECT_FALSE(fs::exists(d / "m.model"));
  // The limit is documented.
  const CliRun h = runShell(d, exe() + " object-train --help");
  EXPECT_NE(h.out.find("16 Mpx"), std::string::npos) << h.out;
}

// "A 1.7 MB MJPEG AVI of two 12000x12000 frames takes observe to 5.95 GB; the 100 Mpx limit is not
// applied to video frames: check the container's declared frame size before decoding frames."
TEST(Issue22Observe, Finding10ObserveVideoFrameLimit) {
  const TempDir d("h22obs_Finding10ObserveVideoFrameLimit");
  {
    // 10240 x 10240 grey frames (104.9 Mpx): a 2.5 MB file.
    cv::VideoWriter vw(d / "big.avi", cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                       cv::Size(10240, 10240), false);
    ASSERT_TRUE(vw.isOpened()) << "OpenCV cannot write an MJPG AVI here";
    const cv::Mat img(10240, 10240, CV_8UC1, cv::Scalar(100));
    vw.write(img);
    vw.write(img);
  }
  long peak = 0;
  const CliRun r = runMeasured(d, exe() + " observe --video big.avi --output-dir out", peak);
  expectOneError(r, "observe", {"big.avi", "10240x10240", "more than the limit of 100"});
  EXPECT_LT(peak, 600 * 1024) << "frames were decoded and processed before their size was checked";
  EXPECT_FALSE(fs::exists(d / "out"));
}

// "view --size 16384x16384 takes 9.8 GB and 28 s: apply the pixel limit to the render size."
TEST(Issue22Observe, Finding10ViewRenderSizeLimit) {
  const TempDir d("h22obs_Finding10ViewRenderSizeLimit");
  {
    std::ofstream f(d / "c.bin", std::ios::binary);
    for (int i = 0; i < 64; ++i) {
      const float p[4] = {float(i % 8), float(i / 8), 0.1f * float(i % 3), 1.0f};
      f.write(reinterpret_cast<const char*>(p), sizeof p);
    }
  }
  for (const std::string flag : {"--size 16384x16384", "--size 12000x9000", "--camera 0.1,100/0,0,0/5,5,5/0,0,1/0.8/16384,16384"}) {
    // No display: the old build would have tried to render (9.8 GB for 16384x16384).
    const CliRun r = runShell(d, "env -u DISPLAY timeout -k 3 60 " + exe() + " view c.bin " + flag + " --screenshot o.png");
    EXPECT_EQ(r.code, 2) << flag << ": " << r.err;
    EXPECT_NE(lastLine(r.err).find("more than the limit of 100 Mpx"), std::string::npos) << flag << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "o.png"));
  }
}

// "A PLY header of 200 000 properties takes 17.5 s to refuse, with a 690 KB error line: make header
// parsers linear and error lines short (check PCD too)."
TEST(Issue22Observe, Finding10PlyAndPcdHeadersOfManyProperties) {
  const TempDir d("h22obs_Finding10PlyAndPcdHeadersOfManyProperties");
  const int n = 200000;
  {
    std::ofstream f(d / "props.ply", std::ios::binary);
    f << "ply\nformat ascii 1.0\nelement vertex 1\n";
    for (int i = 0; i < n; ++i) f << "property float p" << i << "\n";
    f << "end_header\n";
    for (int i = 0; i < n; ++i) f << (i ? " 1" : "1");
    f << "\n";
  }
  {
    std::ofstream f(d / "fields.pcd", std::ios::binary);
    f << "VERSION 0.7\nFIELDS";
    for (int i = 0; i < n; ++i) f << " f" << i;
    f << "\nSIZE";
    for (int i = 0; i < n; ++i) f << " 4";
    f << "\nTYPE";
    for (int i = 0; i < n; ++i) f << " F";
    f << "\nCOUNT";
    for (int i = 0; i < n; ++i) f << " 1";
    f << "\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n";
    for (int i = 0; i < n; ++i) f << (i ? " 1" : "1");
    f << "\n";
  }
  for (const std::string in : {"props.ply", "fields.pcd"}) {
    // Refused in well under a second now; the hang guard is generous.
    const CliRun r = runShell(d, "timeout -k 3 60 " + exe() + " ground " + in + " --output o.label");
    expectOneError(r, "ground", {in, "missing x/y/z"});
    EXPECT_LT(r.err.size(), 1000u) << "an error line of " << r.err.size() << " bytes";
    EXPECT_NE(r.err.find("(200000 fields)"), std::string::npos) << r.err.substr(0, 300);
    EXPECT_FALSE(fs::exists(d / "o.label"));
  }
}

// ---- 13 --------------------------------------------------------------------------------------

// Finding 13: "observe --frames drops a FIFO, directory, symlink loop or /dev/zero link from the
// frame list ("39/39 frames"), where online reports them; share one way."
TEST(Issue22Observe, Finding13FrameFoldersReportBadEntries) {
  const TempDir d("h22obs_Finding13FrameFoldersReportBadEntries");
  fs::create_directories(d / "f");
  for (int k = 0; k < 6; ++k) writeFrame(d / ("f/" + std::to_string(k) + ".png"), 64, 48, unsigned(k));
  struct Bad {
    const char* name;
    const char* problem;
  };
  for (const Bad& b : {Bad{"9.png", "is a FIFO (named pipe)"}, Bad{"10.png", "is a folder"},
                       Bad{"11.png", "Too many levels of symbolic links"}, Bad{"12.png", "is a device"},
                       Bad{"13.png", "no such file (a broken link)"}}) {
    const std::string p = d / ("f/" + std::string(b.name));
    const std::string kind = b.problem;
    if (kind.find("FIFO") != std::string::npos) ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0);
    else if (kind.find("folder") != std::string::npos) fs::create_directory(p);
    else if (kind.find("levels") != std::string::npos) fs::create_symlink(b.name, p);
    else if (kind.find("device") != std::string::npos) fs::create_symlink("/dev/zero", p);
    else fs::create_symlink("gone.png", p);
    const CliRun r = runShell(d, "timeout -k 3 20 " + exe() + " observe --frames f --output-dir out");
    expectOneError(r, "observe", {std::string("f/") + b.name, b.problem});
    EXPECT_FALSE(fs::exists(d / "out"));
    fs::remove(p);
  }
}

// The same check in online's sequence reader (one way for every frame folder: io::listFiles).
TEST(Issue22Observe, Finding13OnlineReportsBadEntries) {
  const TempDir d("h22obs_Finding13OnlineReportsBadEntries");
  CliRun r = runShell(d, exe() + " simulate forest --frames 2 --seed 1 --output-dir seq");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(::mkfifo((d / "seq/image_2/000002.png").c_str(), 0644), 0);
  r = runShell(d, "timeout -k 3 30 " + exe() + " online --sequence seq --output-dir out");
  expectOneError(r, "online", {"image_2/000002.png", "is a FIFO (named pipe)"});
  EXPECT_FALSE(fs::exists(d / "out"));
}

// "object-train --person p --vehicle p (the same folder twice, also via different spellings/links)
// is refused."
TEST(Issue22Observe, Finding13ObjectTrainOneFolderForTwoClasses) {
  const TempDir d("h22obs_Finding13ObjectTrainOneFolderForTwoClasses");
  writeCrops(d / "c/p", 0, 10, 1);
  writeCrops(d / "c/v", 1, 10, 2);
  fs::create_directory_symlink("c/p", d / "plink");
  for (const std::string args : {"--person c/p --vehicle c/p", "--person c/p --vehicle ./c//p/", "--person c/p --vehicle plink",
                                 "--person c --vehicle c/v", "--person c/p --vehicle c",
                                 "--person c/p --vehicle c/v --other plink"}) {
    const CliRun r = runShell(d, "timeout -k 3 20 " + exe() + " object-train " + args + " --output m.model --folds 3");
    expectOneError(r, "object-train", {"is reached from both"});
    EXPECT_FALSE(fs::exists(d / "m.model")) << args;
  }
  // A crop file linked into the other class's folder.
  fs::create_symlink("../p/crop0.png", d / "c/v/alias.png");
  const CliRun r = runShell(d, exe() + " object-train --person c/p --vehicle c/v --output m.model --folds 3");
  expectOneError(r, "object-train", {"c/v/alias.png", "is the same file as", "--person"});
}

// "1x1 crops are refused (a documented minimum crop size)."
TEST(Issue22Observe, Finding13ObjectTrainRefusesTinyCrops) {
  const TempDir d("h22obs_Finding13ObjectTrainRefusesTinyCrops");
  writeCrops(d / "p", 0, 10, 1);
  writeCrops(d / "v", 1, 10, 2);
  io::writeImage(d / "v/dot.png", cv::Mat(1, 1, CV_8UC3, cv::Scalar(1, 2, 3)));
  const CliRun r = runShell(d, exe() + " object-train --person p --vehicle v --output m.model --folds 3");
  expectOneError(r, "object-train", {"v/dot.png", "crop is 1x1", "minimum of 8 pixels a side"});
  EXPECT_FALSE(fs::exists(d / "m.model"));
  const CliRun h = runShell(d, exe() + " object-train --help");
  EXPECT_NE(h.out.find(">= 8 pixels"), std::string::npos) << h.out;
}

// ---- 15 --------------------------------------------------------------------------------------

// Finding 15 (part): "A PNG without IEND is accepted. Corrupt JPEG and MJPEG frames are decoded
// with concealment and no warning (at least a warning line naming the file/frame; for still
// images an error)."
TEST(Issue22Observe, Finding15PngWithoutIendRefused) {
  const TempDir d("h22obs_Finding15PngWithoutIendRefused");
  fs::create_directories(d / "f");
  for (int k = 0; k < 4; ++k) writeFrame(d / ("f/" + std::to_string(k) + ".png"), 64, 48, unsigned(k));
  std::string b = slurp(d / "f/2.png");
  ASSERT_EQ(b.compare(b.size() - 8, 4, "IEND"), 0);
  b.resize(b.size() - 12);  // the IEND chunk cut off
  std::ofstream(d / "f/2.png", std::ios::binary) << b;
  CliRun r = runShell(d, exe() + " observe --frames f --output-dir out");
  expectOneError(r, "observe", {"f/2.png", "PNG: truncated"});
  EXPECT_FALSE(fs::exists(d / "out"));
  // The same file as a crop.
  writeCrops(d / "p", 0, 10, 1);
  writeCrops(d / "v", 1, 10, 2);
  fs::copy_file(d / "f/2.png", d / "p/cut.png");
  r = runShell(d, exe() + " object-train --person p --vehicle v --output m.model --folds 3");
  expectOneError(r, "object-train", {"p/cut.png", "PNG: truncated"});
  EXPECT_FALSE(fs::exists(d / "m.model"));
}

TEST(Issue22Observe, Finding15CorruptStillJpegRefused) {
  const TempDir d("h22obs_Finding15CorruptStillJpegRefused");
  fs::create_directories(d / "f");
  for (int k = 0; k < 4; ++k) {
    cv::Mat m(120, 160, CV_8UC3);
    cv::RNG rng(unsigned(k + 1));
    rng.fill(m, cv::RNG::UNIFORM, cv::Scalar(40, 40, 40), cv::Scalar(220, 220, 220));
    cv::GaussianBlur(m, m, cv::Size(5, 5), 1.5);
    ASSERT_TRUE(cv::imwrite(d / ("f/" + std::to_string(k) + ".jpg"), m));
  }
  damageJpegData(d / "f/1.jpg", {0});
  const CliRun r = runShell(d, exe() + " observe --frames f --output-dir out");
  expectOneError(r, "observe", {"f/1.jpg", "JPEG: truncated or corrupt data"});
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Issue22Observe, Finding15CorruptMjpegFrameWarned) {
  const TempDir d("h22obs_Finding15CorruptMjpegFrameWarned");
  ASSERT_TRUE(writeVideo(d / "v.avi", 40)) << "OpenCV cannot write an MJPG AVI here";
  damageJpegData(d / "v.avi", {5});
  const std::string before = slurp(d / "v.avi");
  const CliRun r = runShell(d, exe() + " observe --video v.avi --output-dir out");
  // A still scene with one box: too few paths, so it fails; the damaged frame is named first.
  std::string warning;
  for (const std::string& line : split(r.err, '\n'))
    if (line.find("warning") != std::string::npos) warning += line + "\n";
  EXPECT_NE(warning.find("v.avi: frame 5: damaged data"), std::string::npos) << r.err;
  EXPECT_EQ(count(warning, "\n"), 1u) << "one warning line for one damaged frame: " << r.err;
  EXPECT_EQ(slurp(d / "v.avi"), before);
}

// ---- 16 --------------------------------------------------------------------------------------

// Finding 16 (part): "FFmpeg's own log (44-57 lines) reaches stderr on a bad video; silence it and
// give one line. observe --video X --frames Y says "--frames given twice": say they are
// exclusive."
TEST(Issue22Observe, Finding16FfmpegLogSilenced) {
  const TempDir d("h22obs_Finding16FfmpegLogSilenced");
  ASSERT_TRUE(writeVideo(d / "v.avi", 40)) << "OpenCV cannot write an MJPG AVI here";
  std::vector<int> all;
  for (int k = 0; k < 40; ++k) all.push_back(k);
  damageJpegData(d / "v.avi", all);
  CliRun r = runShell(d, exe() + " observe --video v.avi --output-dir out");
  EXPECT_EQ(count(r.err, "[mjpeg @"), 0u) << r.err;
  EXPECT_EQ(count(r.err, " @ 0x"), 0u) << r.err;
  EXPECT_LE(count(r.err, "\n"), 5u) << r.err;
  EXPECT_NE(r.err.find("v.avi: frame 0: damaged data"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames had damaged data"), std::string::npos) << r.err;
  // A truncated video: the error line alone (and the damaged last frame), no FFmpeg line.
  ASSERT_TRUE(writeVideo(d / "t.avi", 40));
  std::string b = slurp(d / "t.avi");
  b.resize(b.size() / 2);
  std::ofstream(d / "t.avi", std::ios::binary) << b;
  r = runShell(d, exe() + " observe --video t.avi --output-dir out");
  expectOneError(r, "observe", {"t.avi", "truncated"});
  EXPECT_EQ(count(r.err, " @ 0x"), 0u) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(Issue22Observe, Finding16VideoAndFramesExclusive) {
  const TempDir d("h22obs_Finding16VideoAndFramesExclusive");
  fs::create_directories(d / "f");
  const CliRun r = runShell(d, exe() + " observe --video a.avi --frames f --output-dir out");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(lastLine(r.err).find("--video, --frames and --bag are exclusive"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// ---- 18 --------------------------------------------------------------------------------------

// Finding 18: "New command terramap object-eval --model M --person DIR --vehicle DIR [--other DIR]
// prints the accuracy per folder and the confusion matrix of a model on crops it was not trained
// on, so users can check the shipped model on their own crops."
TEST(Issue22Observe, Finding18ObjectEvalScoresHeldOutCrops) {
  const TempDir d("h22obs_Finding18ObjectEvalScoresHeldOutCrops");
  writeCrops(d / "train/p", 0, 24, 1);
  writeCrops(d / "train/v", 1, 24, 2);
  CliRun r = runShell(d, exe() + " object-train --person train/p --vehicle train/v --output m.model --folds 4 --group-size 4");
  ASSERT_EQ(r.code, 0) << r.err;
  writeCrops(d / "test/p/cam1", 0, 8, 11);
  writeCrops(d / "test/p/cam2", 0, 7, 12);
  writeCrops(d / "test/v", 1, 9, 13);
  r = runShell(d, exe() + " object-eval --model m.model --person test/p --vehicle test/v --json s/score.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("on 24 crops from 3 folders: accuracy"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("person/cam1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("person/cam2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("confusion (rows truth, columns predicted)"), std::string::npos) << r.out;
  // Crops this separable are all right: the confusion is diagonal.
  EXPECT_NE(r.out.find("accuracy 1.0000 (24 of 24)"), std::string::npos) << r.out;
  const std::string j = slurp(d / "s/score.json");
  EXPECT_NE(j.find("\"command\": \"object-eval\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"confusion\""), std::string::npos) << j;
  EXPECT_NE(j.find("person/cam2"), std::string::npos) << j;
  // The shipped model by default.
  r = runShell(d, exe() + " object-eval --person test/p --vehicle test/v");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("models/object.model on 24 crops"), std::string::npos) << r.out;
  // --help names it.
  r = runShell(d, exe() + " object-eval --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("object-eval"), std::string::npos) << r.out;
  r = runShell(d, exe() + " --help");
  EXPECT_NE(r.out.find("object-eval"), std::string::npos) << r.out;
}

TEST(Issue22Observe, Finding18ObjectEvalBadInput) {
  const TempDir d("h22obs_Finding18ObjectEvalBadInput");
  writeCrops(d / "p", 0, 6, 1);
  writeCrops(d / "v", 1, 6, 2);
  CliRun r = runShell(d, exe() + " object-eval --model nowhere.model --person p --json o.json");
  expectOneError(r, "object-eval", {"nowhere.model"});
  EXPECT_FALSE(fs::exists(d / "o.json"));
  std::ofstream(d / "bad.model") << "not a model\n";
  r = runShell(d, exe() + " object-eval --model bad.model --person p --json o.json");
  expectOneError(r, "object-eval", {"bad.model"});
  EXPECT_FALSE(fs::exists(d / "o.json"));
  r = runShell(d, exe() + " object-eval --person nowhere --json o.json");
  expectOneError(r, "object-eval", {"nowhere", "no such folder"});
  r = runShell(d, exe() + " object-eval --person p --vehicle p --json o.json");
  expectOneError(r, "object-eval", {"is reached from both"});
  io::writeImage(d / "v/dot.png", cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3)));
  r = runShell(d, exe() + " object-eval --person p --vehicle v --json o.json");
  expectOneError(r, "object-eval", {"v/dot.png", "crop is 2x2"});
  EXPECT_FALSE(fs::exists(d / "o.json"));
  r = runShell(d, exe() + " object-eval --json o.json");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(lastLine(r.err).find("give at least one of --person"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace terramap::testing
