// RGB-D sequence folders (TUM RGB-D, Redwood / ICL-NUIM): the frame index, no pixel read here.
#include "terramap/io/rgbd_sequence.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/yaml.hpp"
#include "cloud_io.hpp"

namespace terramap::io {

namespace fs = std::filesystem;

const char* toString(RgbdLayout layout) { return layout == RgbdLayout::kTum ? "tum" : "redwood"; }

void RgbdSequenceOptions::validate() const {
  require(std::isfinite(max_dt) && max_dt > 0 && max_dt <= 1, "max_dt must be in (0, 1] s, got " + std::to_string(max_dt));
  require(std::isfinite(depth_scale) && depth_scale >= 0,
          "depth_scale must be >= 0 (units per metre; 0 = the layout's), got " + std::to_string(depth_scale));
}

namespace {

bool isFolder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
bool isRegular(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool pathExists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

/// A file the folder may hold (camera.json, groundtruth.txt, trajectory.log): false when absent,
/// true when a readable regular file; FileError when it is something else (a folder, a FIFO...),
/// which would otherwise be passed over without a word.
bool optionalFile(const fs::path& p) {
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (st.type() == fs::file_type::not_found) return false;
  detail::checkReadable(p.string());
  return true;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct ListEntry {
  double stamp = 0;
  std::string file;  ///< as written in the list (relative to the folder)
  size_t line = 0;
};

/// A TUM list ("timestamp filename" lines, '#' comments): stamps strictly increasing.
std::vector<ListEntry> readTumList(const fs::path& path) {
  const std::string p = path.string();
  const std::string text = readTextFile(p);
  std::istringstream in(text);
  std::vector<ListEntry> out;
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::vector<std::string> tok = splitBlanks(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = "line " + std::to_string(n) + ": ";
    if (tok.size() != 2) throw FileError(p, where + "expected 'timestamp filename', got " + std::to_string(tok.size()) + " fields");
    ListEntry e;
    if (!parseDouble(tok[0], e.stamp)) throw FileError(p, where + "bad timestamp " + describeBadNumber(tok[0]));
    if (!out.empty() && !(e.stamp > out.back().stamp)) {
      char b[160];
      std::snprintf(b, sizeof b, "timestamps out of order: %.6f is not after %.6f (line %zu)", e.stamp,
                    out.back().stamp, out.back().line);
      throw FileError(p, where + b);
    }
    e.file = tok[1];
    e.line = n;
    out.push_back(std::move(e));
  }
  if (out.empty()) throw FileError(p, "no image listed (empty list)");
  return out;
}

/// "frame N: depth image depth/x.png is missing (rgb.txt line L)"-style check of one file.
void checkListed(const std::string& dir, const std::string& list, const ListEntry& e, int frame, const char* what) {
  const fs::path f = fs::path(dir) / e.file;
  if (isRegular(f)) return;
  const std::string problem = pathExists(f) ? "is not a regular file" : "is missing";
  throw FileError(dir, "frame " + std::to_string(frame) + ": " + what + " " + cleanText(e.file) + " " + problem + " (" +
                           list + " line " + std::to_string(e.line) + ")");
}

RgbdSequence openTum(const std::string& dir, const RgbdSequenceOptions& o) {
  RgbdSequence seq;
  seq.dir = dir;
  seq.layout = RgbdLayout::kTum;
  seq.depth_scale = o.depth_scale > 0 ? o.depth_scale : 5000.0;
  const fs::path rgb_txt = fs::path(dir) / "rgb.txt", depth_txt = fs::path(dir) / "depth.txt";
  for (const fs::path& list : {rgb_txt, depth_txt})  // a folder of the name is named as one
    if (!optionalFile(list)) throw FileError(list.string(), "missing (a TUM RGB-D folder has rgb.txt and depth.txt)");
  const std::vector<ListEntry> rgb = readTumList(rgb_txt), depth = readTumList(depth_txt);
  // Association as the benchmark's associate.py: every (colour, depth) pair within max_dt, the
  // closest first, each image used once; then in colour time order.
  std::vector<std::tuple<double, size_t, size_t>> cand;
  size_t j0 = 0;
  for (size_t i = 0; i < rgb.size(); ++i) {
    while (j0 < depth.size() && depth[j0].stamp < rgb[i].stamp - o.max_dt) ++j0;
    for (size_t j = j0; j < depth.size() && depth[j].stamp <= rgb[i].stamp + o.max_dt; ++j)
      cand.emplace_back(std::abs(depth[j].stamp - rgb[i].stamp), i, j);
  }
  std::sort(cand.begin(), cand.end());
  std::vector<long> depth_of(rgb.size(), -1);
  std::vector<char> depth_used(depth.size(), 0);
  for (const auto& [dt, i, j] : cand) {
    (void)dt;
    if (depth_of[i] >= 0 || depth_used[j]) continue;
    depth_of[i] = long(j);
    depth_used[j] = 1;
  }
  for (size_t i = 0; i < rgb.size(); ++i) {
    if (depth_of[i] < 0) {
      ++seq.unmatched_color;
      continue;
    }
    const ListEntry& d = depth[size_t(depth_of[i])];
    RgbdFrameFiles f;
    f.index = int(seq.frames.size());
    f.stamp = rgb[i].stamp;
    checkListed(dir, "rgb.txt", rgb[i], f.index, "colour image");
    checkListed(dir, "depth.txt", d, f.index, "depth image");
    f.color = (fs::path(dir) / rgb[i].file).string();
    f.depth = (fs::path(dir) / d.file).string();
    seq.frames.push_back(std::move(f));
  }
  if (seq.frames.empty()) {
    char b[200];
    std::snprintf(b, sizeof b, "no colour image of rgb.txt (%zu) has a depth image of depth.txt (%zu) within %g s",
                  rgb.size(), depth.size(), o.max_dt);
    throw FileError(dir, b);
  }
  const fs::path gt = fs::path(dir) / "groundtruth.txt";
  if (optionalFile(gt)) seq.truth = gt.string();
  const fs::path cam = fs::path(dir) / "camera.json";
  if (optionalFile(cam)) seq.intrinsics = parseIntrinsics(cam.string());
  return seq;
}

std::string stem(const std::string& name) { return fs::path(name).stem().string(); }

RgbdSequence openRedwood(const std::string& dir, const std::string& color_sub, const RgbdSequenceOptions& o) {
  RgbdSequence seq;
  seq.dir = dir;
  seq.layout = RgbdLayout::kRedwood;
  seq.depth_scale = o.depth_scale > 0 ? o.depth_scale : 1000.0;
  const fs::path cdir = fs::path(dir) / color_sub, ddir = fs::path(dir) / "depth";
  const std::vector<std::string> color = listFiles(cdir.string(), {".png", ".jpg", ".jpeg"});
  const std::vector<std::string> depth = listFiles(ddir.string(), {".png"});
  if (color.empty()) throw FileError(cdir.string(), "no colour image (.png, .jpg) in the folder");
  if (depth.empty()) throw FileError(ddir.string(), "no depth image (.png) in the folder");
  if (color.size() != depth.size()) {
    std::string detail;
    // Name the first frame whose partner is missing when the names pair by stem (00007.jpg / 00007.png).
    for (size_t k = 0; k < std::min(color.size(), depth.size()); ++k) {
      if (stem(color[k]) == stem(depth[k])) continue;
      const bool color_first = naturalLess(stem(color[k]), stem(depth[k]));
      detail = color_first ? "; frame " + std::to_string(k) + ": depth image for " + color_sub + "/" + cleanText(color[k]) + " is missing"
                           : "; frame " + std::to_string(k) + ": colour image for depth/" + cleanText(depth[k]) + " is missing";
      break;
    }
    if (detail.empty()) {
      const size_t k = std::min(color.size(), depth.size());
      detail = color.size() > depth.size()
                   ? "; frame " + std::to_string(k) + ": depth image for " + color_sub + "/" + cleanText(color[k]) + " is missing"
                   : "; frame " + std::to_string(k) + ": colour image for depth/" + cleanText(depth[k]) + " is missing";
    }
    throw FileError(dir, std::to_string(color.size()) + " colour images in " + color_sub + "/ but " +
                             std::to_string(depth.size()) + " depth images in depth/" + detail);
  }
  for (size_t k = 0; k < color.size(); ++k) {
    RgbdFrameFiles f;
    f.index = int(k);
    f.stamp = double(k);
    f.color = (cdir / color[k]).string();
    f.depth = (ddir / depth[k]).string();
    seq.frames.push_back(std::move(f));
  }
  // Truth: trajectory.log, else the one .log of the folder.
  const fs::path tl = fs::path(dir) / "trajectory.log";
  if (optionalFile(tl)) {
    seq.truth = tl.string();
  } else {
    std::vector<std::string> logs;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (lower(it->path().extension().string()) == ".log" && optionalFile(it->path()))
        logs.push_back(it->path().filename().string());
    if (ec) throw FileError(dir, "cannot list the folder: " + ec.message());
    std::sort(logs.begin(), logs.end(), naturalLess);
    if (logs.size() > 1)
      throw FileError(dir, std::to_string(logs.size()) + " .log trajectories (" + cleanText(logs[0]) + ", " +
                               cleanText(logs[1]) + (logs.size() > 2 ? ", ..." : "") +
                               "): which is the truth? Keep one, or name it trajectory.log");
    if (logs.size() == 1) seq.truth = (fs::path(dir) / logs[0]).string();
  }
  const fs::path cam = fs::path(dir) / "camera.json";
  if (optionalFile(cam)) seq.intrinsics = parseIntrinsics(cam.string());
  return seq;
}

// ---- intrinsics ----------------------------------------------------------------------------

/// Open3D's camera.json (PinholeCameraIntrinsic: width, height, intrinsic_matrix column-major),
/// read with yaml-cpp (YAML 1.2 holds JSON); numbers go through the strict parser.
PinholeIntrinsics intrinsicsFromJson(const std::string& path, const std::string& text) {
  const YAML::Node root = loadYaml(text, path);
  if (!root.IsMap()) throw FileError(path, "not a JSON object (Open3D camera.json: width, height, intrinsic_matrix)");
  auto number = [&](const YAML::Node& n, const std::string& what) {
    double v = 0;
    if (n.IsScalar() && n.Tag() != "?")  // quoted: a JSON string, not a number
      throw FileError(path, what + " must be a number, got the string \"" + cleanText(n.Scalar().substr(0, 40)) + "\"");
    if (!n.IsScalar() || !parseDouble(n.Scalar(), v))
      throw FileError(path, what + " must be a number" +
                                (n.IsScalar() ? ", got " + describeBadNumber(n.Scalar()) : std::string()));
    return v;
  };
  const YAML::Node m = root["intrinsic_matrix"];
  if (!m) throw FileError(path, "no \"intrinsic_matrix\" (Open3D camera.json: width, height, intrinsic_matrix)");
  if (!m.IsSequence() || m.size() != 9) throw FileError(path, "\"intrinsic_matrix\" must be an array of 9 numbers");
  std::vector<double> a;
  for (const auto& e : m) a.push_back(number(e, "\"intrinsic_matrix\" entry"));
  double wh[2];
  for (int k = 0; k < 2; ++k) {
    const char* key = k ? "height" : "width";
    const YAML::Node n = root[key];
    if (!n) throw FileError(path, std::string("no \"") + key + "\"");
    wh[k] = number(n, std::string("\"") + key + "\"");
    if (wh[k] != std::floor(wh[k]) || wh[k] < 1 || wh[k] > 1e6)
      throw FileError(path, "\"width\" and \"height\" must be positive whole numbers");
  }
  // column-major: fx 0 0, 0 fy 0, cx cy 1
  if (a[1] != 0 || a[2] != 0 || a[3] != 0 || a[5] != 0 || a[8] != 1)
    throw FileError(path, "\"intrinsic_matrix\" is not [fx, 0, 0, 0, fy, 0, cx, cy, 1] (column-major, no skew)");
  PinholeIntrinsics K;
  K.fx = a[0];
  K.fy = a[4];
  K.cx = a[6];
  K.cy = a[7];
  K.width = int(wh[0]);
  K.height = int(wh[1]);
  return K;
}

/// fx, fy, cx, cy and the image size.
PinholeIntrinsics intrinsicsOf(const double v[4], int width, int height) {
  PinholeIntrinsics K;
  K.fx = v[0];
  K.fy = v[1];
  K.cx = v[2];
  K.cy = v[3];
  K.width = width;
  K.height = height;
  return K;
}

PinholeIntrinsics intrinsicsFromText(const std::string& path, const std::string& text, int width, int height) {
  std::vector<std::string> tok;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t hash = line.find('#');
    for (const std::string& t : splitBlanks(hash == std::string::npos ? line : line.substr(0, hash))) tok.push_back(t);
  }
  if (tok.size() != 4 && tok.size() != 6)
    throw FileError(path, "expected 'fx fy cx cy [width height]' (4 or 6 numbers), got " + std::to_string(tok.size()) + " values");
  double v[4];
  for (int k = 0; k < 4; ++k)
    if (!parseDouble(tok[size_t(k)], v[k])) throw FileError(path, "bad number " + describeBadNumber(tok[size_t(k)]));
  PinholeIntrinsics K = intrinsicsOf(v, width, height);
  if (tok.size() == 6) {
    int64_t wh[2];
    for (int k = 0; k < 2; ++k)
      if (!parseInt64(tok[size_t(4 + k)], wh[k], 1, 1000000))
        throw FileError(path, "bad image size " + describeBadNumber(tok[size_t(4 + k)]) + " (a whole number of pixels)");
    K.width = int(wh[0]);
    K.height = int(wh[1]);
  }
  return K;
}

}  // namespace

PinholeIntrinsics parseIntrinsics(const std::string& text_or_file, int width, int height) {
  if (text_or_file.empty()) throw Error("intrinsics: empty (expected fx,fy,cx,cy or a file)");
  const bool file = pathExists(text_or_file);
  if (!file) {
    if (text_or_file.find(',') == std::string::npos)
      throw Error("intrinsics '" + cleanText(text_or_file) + "': no such file, and not fx,fy,cx,cy");
    std::vector<std::string> parts;
    size_t b = 0;
    for (;;) {
      const size_t e = text_or_file.find(',', b);
      parts.push_back(text_or_file.substr(b, e == std::string::npos ? std::string::npos : e - b));
      if (e == std::string::npos) break;
      b = e + 1;
    }
    if (parts.size() != 4)
      throw Error("intrinsics '" + cleanText(text_or_file) + "': expected 4 numbers fx,fy,cx,cy, got " + std::to_string(parts.size()));
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!parseDouble(parts[size_t(k)], v[k]))
        throw Error("intrinsics '" + cleanText(text_or_file) + "': bad number " + describeBadNumber(parts[size_t(k)]));
    PinholeIntrinsics K = intrinsicsOf(v, width, height);
    try {
      K.validate();
    } catch (const Error& e) {
      throw Error("intrinsics '" + cleanText(text_or_file) + "': " + e.what());
    }
    return K;
  }
  const std::string text = readTextFile(text_or_file);
  const size_t first = text.find_first_not_of(" \t\r\n");
  const bool json = lower(fs::path(text_or_file).extension().string()) == ".json" ||
                    (first != std::string::npos && text[first] == '{');
  PinholeIntrinsics K = json ? intrinsicsFromJson(text_or_file, text) : intrinsicsFromText(text_or_file, text, width, height);
  try {
    K.validate();
  } catch (const Error& e) {
    throw FileError(text_or_file, e.what());
  }
  return K;
}

RgbdSequence openRgbdSequence(const std::string& dir, const RgbdSequenceOptions& options) {
  options.validate();
  if (dir.empty()) throw Error("RGB-D sequence: empty folder name");
  if (!pathExists(dir)) throw FileError(dir, "no such folder");
  if (!isFolder(dir)) throw FileError(dir, "is not a folder (an RGB-D sequence is a folder)");
  const fs::path d(dir);
  if (pathExists(d / "rgb.txt") || pathExists(d / "depth.txt")) return openTum(dir, options);
  if (isFolder(d / "depth")) {
    std::vector<std::string> subs;
    for (const char* sub : {"color", "image", "rgb"})
      if (isFolder(d / sub)) subs.push_back(sub);
    if (subs.size() > 1)
      throw FileError(dir, "two colour folders, " + subs[0] + "/ and " + subs[1] + "/: which holds the frames? Keep one");
    if (subs.size() == 1) return openRedwood(dir, subs[0], options);
  }
  throw FileError(dir, "neither a TUM RGB-D folder (rgb.txt, depth.txt) nor a Redwood / ICL-NUIM folder "
                       "(color/, image/ or rgb/, and depth/)");
}

}  // namespace terramap::io
