// The camera + LIDAR sequence index of camera_sequence.hpp.
#include "terramap/io/camera_sequence.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <system_error>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kImageExts = {".png", ".jpg", ".jpeg"};
const std::vector<std::string> kScanExts = {".bin", ".pcd", ".ply"};

bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string stemOf(const std::string& name) { return fs::path(name).stem().string(); }

/// What `p` is ("a file", "a FIFO (named pipe)"... io::pathKind), for a message.
std::string kindOf(const fs::path& p) {
  const std::string k = pathKind(p.string());
  return k.empty() ? "unreadable" : k;
}

/// The entry of `folder` for frame `stem` (the first of `exts` that exists, else the first) and
/// what is wrong with it: "missing" when absent, else what it is ("is a folder, not a file": a
/// folder named 000001.png is not listed as a file, and "missing" would send one looking for it).
std::pair<fs::path, std::string> frameEntry(const fs::path& folder, const std::string& stem,
                                            const std::vector<std::string>& exts) {
  std::error_code ec;
  for (const std::string& e : exts) {
    const fs::path p = folder / (stem + e);
    if (fs::exists(p, ec)) return {p, "is " + kindOf(p) + ", not a file"};
  }
  return {folder / (stem + exts.front()), "missing"};
}

/// The frame number of a stem made of digits ("000001" and "1" are both frame 1), else the stem.
std::string frameNumber(const std::string& stem) {
  if (stem.empty() || stem.find_first_not_of("0123456789") != std::string::npos) return stem;
  const size_t nz = stem.find_first_not_of('0');
  return nz == std::string::npos ? "0" : stem.substr(nz);
}

/// stem -> file name of the files of `folder` with one of `exts` (folder absent: empty map; a
/// file or anything else in its place is refused, it would be passed over without a word). Two
/// files of one frame are refused: one stem (NAME.png, NAME.jpg) or one frame number
/// (000001.png, 1.png).
std::map<std::string, std::string> byStem(const fs::path& folder, const std::vector<std::string>& exts,
                                          const char* what, const char* holds) {
  std::map<std::string, std::string> out;
  std::map<std::string, std::string> by_number;  // frame number -> file name
  std::error_code ec;
  if (!fs::exists(folder, ec)) return out;
  if (!isDir(folder))
    throw FileError(folder.string(), "is " + kindOf(folder) + ", not a folder (" + folder.filename().string() + "/ holds " +
                                         holds + ")");
  for (const std::string& n : listFiles(folder.string(), exts)) {
    const std::string s = stemOf(n);
    const auto it = out.find(s);
    if (it != out.end())
      throw FileError((folder / n).string(),
                      "frame " + s + " has two " + what + ": " + it->second + " and " + n + "; keep one");
    const auto jt = by_number.find(frameNumber(s));
    if (jt != by_number.end())
      throw FileError((folder / n).string(), "frame " + frameNumber(s) + " has two " + what + ": " + jt->second + " and " +
                                                 n + " (one frame number); keep one");
    out[s] = n;
    by_number[frameNumber(s)] = n;
  }
  return out;
}

}  // namespace

const char* toString(SequenceCalibration c) {
  switch (c) {
    case SequenceCalibration::kYaml: return "yaml";
    case SequenceCalibration::kKittiFile: return "kitti";
    case SequenceCalibration::kKittiFrames: return "kitti-per-frame";
  }
  return "?";
}

void CameraSequenceOptions::validate() const {
  require(lidar_every >= 0 && lidar_every <= 1000000,
          "lidar_every must be in [0, 1000000], got " + std::to_string(lidar_every));
}

CameraSequence openCameraSequence(const std::string& dir, const CameraSequenceOptions& options) {
  options.validate();
  std::error_code ec;
  const fs::path d(dir);
  if (!fs::exists(d, ec)) throw FileError(dir, "no such folder");
  if (!isDir(d)) throw FileError(dir, "not a folder (a sequence is a folder with image_2/, velodyne/ and a calibration)");
  const fs::path images_dir = d / "image_2";
  if (!isDir(images_dir))
    throw FileError(dir, "no image_2/ folder: not a sequence (expected image_2/NNNNNN.png, velodyne/NNNNNN.bin and "
                         "calib.yaml, calib.txt or calib/)");
  const auto images = byStem(images_dir, kImageExts, "images", "the frames' images");
  if (images.empty()) throw FileError(images_dir.string(), "no images (.png, .jpg, .jpeg): an empty sequence");
  const auto scans = byStem(d / "velodyne", kScanExts, "scans", "the frames' scans, NNNNNN.bin");
  const auto truths = byStem(d / "gt_2", {".png"}, "truth images", "the frames' truth images, NNNNNN.png");

  CameraSequence seq;
  seq.dir = dir;
  // Calibration: exactly one of calib.yaml / calib.yml / calib.txt / calib/.
  std::vector<std::pair<SequenceCalibration, fs::path>> calibs;
  std::error_code ec2;
  for (const char* n : {"calib.yaml", "calib.yml", "calib.txt"})
    if (fs::exists(d / n, ec2) && !isFile(d / n))
      throw FileError((d / n).string(), "is " + kindOf(d / n) + ", not a calibration file");
  if (fs::exists(d / "calib", ec2) && !isDir(d / "calib"))
    throw FileError((d / "calib").string(), "is " + kindOf(d / "calib") + ", not a folder (calib/ holds a KITTI "
                                                                           "calibration a frame, NNNNNN.txt)");
  for (const char* n : {"calib.yaml", "calib.yml"})
    if (isFile(d / n)) calibs.emplace_back(SequenceCalibration::kYaml, d / n);
  if (isFile(d / "calib.txt")) calibs.emplace_back(SequenceCalibration::kKittiFile, d / "calib.txt");
  if (isDir(d / "calib")) calibs.emplace_back(SequenceCalibration::kKittiFrames, d / "calib");
  if (calibs.empty())
    throw FileError(dir, "no calibration (expected calib.yaml, calib.txt or a calib/ folder of NNNNNN.txt)");
  if (calibs.size() > 1)
    throw FileError(dir, "two calibrations, " + calibs[0].second.filename().string() + " and " +
                             calibs[1].second.filename().string() + "; keep one");
  seq.calibration = calibs[0].first;
  seq.calib_path = calibs[0].second.string();
  std::map<std::string, std::string> frame_calibs;
  if (seq.calibration == SequenceCalibration::kKittiFrames)
    frame_calibs = byStem(d / "calib", {".txt"}, "calibrations", "a KITTI calibration a frame, NNNNNN.txt");

  std::vector<std::string> names;
  for (const auto& kv : images) names.push_back(kv.first);
  std::sort(names.begin(), names.end(), naturalLess);
  seq.total_frames = names.size();
  if (options.max_frames > 0 && names.size() > options.max_frames) names.resize(options.max_frames);
  const std::string& last = names.back();
  const bool cut = names.size() < seq.total_frames;

  // A scan, truth or calibration of a frame (within the kept range) without its image.
  auto checkOrphans = [&](const std::map<std::string, std::string>& files, const char* folder, const char* what) {
    for (const auto& kv : files) {
      if (images.count(kv.first)) continue;
      if (cut && !naturalLess(kv.first, last)) continue;
      const auto [path, problem] = frameEntry(images_dir, kv.first, kImageExts);
      throw FileError(path.string(), problem + ": frame " + kv.first + " has " + what + " (" + folder + "/" + kv.second +
                                         ") but no image");
    }
  };
  checkOrphans(scans, "velodyne", "a scan");
  checkOrphans(truths, "gt_2", "a truth image");
  checkOrphans(frame_calibs, "calib", "a calibration");

  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    CameraSequenceFrame f;
    f.index = i;
    f.name = n;
    f.image = (images_dir / images.at(n)).string();
    if (const auto it = scans.find(n); it != scans.end()) f.scan = (d / "velodyne" / it->second).string();
    if (const auto it = truths.find(n); it != truths.end()) f.truth = (d / "gt_2" / it->second).string();
    if (seq.calibration == SequenceCalibration::kKittiFrames) {
      const auto it = frame_calibs.find(n);
      if (it == frame_calibs.end()) {
        const auto [path, problem] = frameEntry(d / "calib", n, {".txt"});
        throw FileError(path.string(),
                        problem + ": frame " + n + " has no calibration (calib/ holds one KITTI calibration a frame)");
      }
      f.calib = (d / "calib" / it->second).string();
    } else {
      f.calib = seq.calib_path;
    }
    const bool needs_scan = i == 0 || (options.lidar_every > 0 && i % size_t(options.lidar_every) == 0);
    if (needs_scan && f.scan.empty()) {
      const auto [path, problem] = frameEntry(d / "velodyne", n, kScanExts);
      throw FileError(path.string(),
                      problem + ": frame " + n + " needs a scan (" +
                          (i == 0 ? std::string("the first frame trains from the LIDAR")
                                  : "LIDAR training every " + std::to_string(options.lidar_every) + " frames") +
                          ")");
    }
    seq.scans += f.scan.empty() ? 0 : 1;
    seq.truths += f.truth.empty() ? 0 : 1;
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

CameraModel readFrameCalibration(const CameraSequence& seq, size_t frame, int width, int height) {
  require(frame < seq.frames.size(), "readFrameCalibration: frame " + std::to_string(frame) + " of " +
                                         std::to_string(seq.frames.size()));
  const CameraSequenceFrame& f = seq.frames[frame];
  try {
    if (seq.calibration == SequenceCalibration::kYaml) {
      const CameraModel cam = readCalibrationYaml(f.calib);
      if (cam.width != width || cam.height != height)
        throw FileError(f.calib, "is for " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                                     " images, frame " + f.name + " is " + std::to_string(width) + "x" +
                                     std::to_string(height));
      return cam;
    }
    return readKittiCalibAnyStyle(f.calib, width, height);
  } catch (const FileError& e) {
    const std::string p = e.problem();
    if (p.find("frame " + f.name) != std::string::npos) throw;
    throw FileError(e.path(), "frame " + f.name + ": " + p);
  }
}

}  // namespace terramap::io
