// Small fuzzing seeds from the samples in data/ (libFuzzer crawls on 2 MB inputs):
//   fuzz_seedgen DATA_DIR OUT_DIR
// writes OUT_DIR/<harness>/<name> for every harness: the first 200 points of each .bin and
// labels of each .label, 50-point PCDs in the three encodings (float32 and float64 fields, with
// and without intensity / label) written by PCL's writer and terramap's own, the same clouds as
// ascii and binary PLY, small PNGs (colour, grey, 16-bit depth) and JPEGs downscaled from
// data/images, the calibration YAMLs and ground models as they are, a tiny trained visual model,
// a TUM trajectory and a small TIN mesh (io::writeMeshPly). Used by scripts/fuzz; exits non-zero
// with a message on failure.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/learning/svm.hpp"
#include "terramap/vision/visual_classifier.hpp"

namespace fs = std::filesystem;
using namespace terramap;

namespace {

fs::path g_out;

fs::path dir(const std::string& harness) {
  fs::path d = g_out / harness;
  fs::create_directories(d);
  return d;
}

void writeBytes(const fs::path& p, const void* data, size_t n) {
  std::ofstream f(p, std::ios::binary);
  f.write(static_cast<const char*>(data), std::streamsize(n));
  if (!f) throw Error(p.string() + ": cannot write");
}

std::vector<char> readBytes(const fs::path& p, size_t max_bytes) {
  std::ifstream f(p, std::ios::binary);
  std::vector<char> b(max_bytes);
  f.read(b.data(), std::streamsize(max_bytes));
  b.resize(size_t(f.gcount()));
  return b;
}

/// A PCLPointCloud2 of the points with fields x y z (float32 or float64), optional intensity
/// (float32) and label (uint32).
pcl::PCLPointCloud2 makeCloud(const std::vector<Point>& pts, bool xyz64, bool intensity, bool label) {
  pcl::PCLPointCloud2 c;
  uint32_t off = 0;
  auto add = [&](const char* name, uint8_t type, uint32_t size) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = off;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
    off += size;
  };
  const uint8_t ft = xyz64 ? pcl::PCLPointField::FLOAT64 : pcl::PCLPointField::FLOAT32;
  const uint32_t fs_ = xyz64 ? 8 : 4;
  add("x", ft, fs_);
  add("y", ft, fs_);
  add("z", ft, fs_);
  if (intensity) add("intensity", pcl::PCLPointField::FLOAT32, 4);
  if (label) add("label", pcl::PCLPointField::UINT32, 4);
  c.point_step = off;
  c.width = uint32_t(pts.size());
  c.height = 1;
  c.row_step = c.point_step * c.width;
  c.is_dense = false;
  c.data.resize(size_t(c.row_step));
  for (size_t i = 0; i < pts.size(); ++i) {
    uint8_t* p = c.data.data() + i * c.point_step;
    const float v[3] = {pts[i].x, pts[i].y, pts[i].z};
    for (int k = 0; k < 3; ++k) {
      if (xyz64) {
        const double d = v[k];
        std::memcpy(p + k * 8, &d, 8);
      } else {
        std::memcpy(p + k * 4, &v[k], 4);
      }
    }
    uint32_t o = 3 * fs_;
    if (intensity) {
      std::memcpy(p + o, &pts[i].intensity, 4);
      o += 4;
    }
    if (label) {
      const uint32_t l = uint32_t(i % 3);
      std::memcpy(p + o, &l, 4);
    }
  }
  return c;
}

void cloudSeeds(const std::string& stem, const std::vector<Point>& pts) {
  struct Variant {
    const char* name;
    bool xyz64, intensity, label;
  };
  const Variant variants[] = {{"xyzi", false, true, false}, {"xyz", false, false, false},
                              {"xyzil", false, true, true}, {"xyz64", true, false, true}};
  pcl::PCDWriter pcd;
  pcl::PLYWriter ply;
  for (const Variant& v : variants) {
    const pcl::PCLPointCloud2 c = makeCloud(pts, v.xyz64, v.intensity, v.label);
    const std::string base = stem + "_" + v.name;
    if (pcd.writeASCII((dir("pcd") / (base + "_ascii.pcd")).string(), c) != 0 ||
        pcd.writeBinary((dir("pcd") / (base + "_binary.pcd")).string(), c) != 0 ||
        pcd.writeBinaryCompressed((dir("pcd") / (base + "_compressed.pcd")).string(), c) != 0)
      throw Error(base + ": PCL cannot write the PCD seeds");
    if (ply.writeASCII((dir("ply") / (base + "_ascii.ply")).string(), c) != 0 ||
        ply.writeBinary((dir("ply") / (base + "_binary.ply")).string(), c) != 0)
      throw Error(base + ": PCL cannot write the PLY seeds");
  }
  // terramap's own writer (binary PCD / binary little-endian PLY with an origin comment).
  Scan scan;
  scan.points = pts;
  scan.has_intensity = true;
  scan.origin = Eigen::Vector3d(500000, 4000000, 0);
  std::vector<uint32_t> labels(pts.size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = uint32_t(i % 3);
  io::writeLabeledCloud((dir("pcd") / (stem + "_terramap.pcd")).string(), scan, labels);
  io::writeLabeledCloud((dir("ply") / (stem + "_terramap.ply")).string(), scan, labels);
}

void imageSeeds(const fs::path& p) {
  const std::string stem = p.stem().string();
  const cv::Mat colour = io::readColorImage(p.string());
  cv::Mat small;
  cv::resize(colour, small, cv::Size(48, std::max(1, 48 * colour.rows / colour.cols)), 0, 0, cv::INTER_AREA);
  cv::Mat grey;
  cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  io::writeImage((dir("png") / (stem + "_bgr.png")).string(), small);
  io::writeImage((dir("png") / (stem + "_grey.png")).string(), grey);
  cv::Mat bgra;
  cv::cvtColor(small, bgra, cv::COLOR_BGR2BGRA);
  io::writeImage((dir("png") / (stem + "_bgra.png")).string(), bgra);
  cv::Mat depth;
  grey.convertTo(depth, CV_16UC1, 257.0);
  io::writeImage((dir("png") / (stem + "_depth16.png")).string(), depth);
  const std::vector<int> q = {cv::IMWRITE_JPEG_QUALITY, 75};
  if (!cv::imwrite((dir("jpeg") / (stem + "_bgr.jpg")).string(), small, q) ||
      !cv::imwrite((dir("jpeg") / (stem + "_grey.jpg")).string(), grey, q))
    throw Error(stem + ": cannot write the JPEG seeds");
  const std::vector<int> qp = {cv::IMWRITE_JPEG_QUALITY, 75, cv::IMWRITE_JPEG_PROGRESSIVE, 1};
  if (!cv::imwrite((dir("jpeg") / (stem + "_progressive.jpg")).string(), small, qp))
    throw Error(stem + ": cannot write the JPEG seeds");
}

void visualModelSeed() {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.f, 1.f);
  const int dims = 3;
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int i = 0; i < 24; ++i) {
    const int8_t label = i % 2 ? 1 : -1;
    for (int d = 0; d < dims; ++d) X.push_back(n(rng) + (label > 0 ? 1.5f : -1.5f));
    y.push_back(label);
  }
  VisualModel m;
  m.selected = {0, 4, 9};
  SvmParams sp;
  sp.kernel = SvmParams::Kernel::kRbf;
  sp.C = 10;
  sp.gamma = 0.5;
  m.svm.train(X, y, dims, sp);
  const std::string text = m.serialize();
  writeBytes(dir("visual_model") / "tiny_rbf.model", text.data(), text.size());
}

void tumSeed() {
  std::vector<io::StampedPose> poses(4);
  for (size_t i = 0; i < poses.size(); ++i) {
    poses[i].stamp = 1305031102.175304 + 0.033 * double(i);
    poses[i].T_world_cam.translation() = Eigen::Vector3d(0.1 * double(i), -0.2, 1.5);
    poses[i].T_world_cam.linear() = Eigen::AngleAxisd(0.1 * double(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  io::writeTumTrajectory((dir("tum") / "four_poses.txt").string(), poses);
}

/// A 4 x 4 vertex grid TIN (18 triangles) as `terramap ground --tin` writes it.
void meshSeed() {
  std::vector<Point> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      v.push_back(Point{2.f * float(c), 2.f * float(r), 0.25f * float((r * 3 + c * 5) % 7), 0.f});
  std::vector<std::array<uint32_t, 3>> t;
  for (uint32_t r = 0; r < 3; ++r)
    for (uint32_t c = 0; c < 3; ++c) {
      const uint32_t i = r * 4 + c;
      t.push_back({i, i + 1, i + 4});
      t.push_back({i + 1, i + 5, i + 4});
    }
  io::writeMeshPly((dir("mesh") / "tin_4x4.ply").string(), v, t, Eigen::Vector3d(500000, 4000000, 12.5));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_seedgen DATA_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path data = argv[1];
  g_out = argv[2];
  try {
    for (const auto& e : fs::directory_iterator(data / "scans")) {
      const fs::path p = e.path();
      const std::string stem = p.stem().string(), ext = p.extension().string();
      if (ext == ".bin") {
        const std::vector<char> b = readBytes(p, 200 * sizeof(Point));
        writeBytes(dir("bin") / (stem + "_200.bin"), b.data(), b.size());
        std::vector<Point> pts(b.size() / sizeof(Point));
        std::memcpy(pts.data(), b.data(), pts.size() * sizeof(Point));
        pts.resize(std::min<size_t>(pts.size(), 50));
        cloudSeeds(stem, pts);
      } else if (ext == ".label") {
        const std::vector<char> b = readBytes(p, 200 * 4);
        writeBytes(dir("label") / (stem + "_200.label"), b.data(), b.size());
      } else if (ext == ".pcd") {
        const Scan s = io::readScan(p.string(), io::ReadOptions{0.0});
        std::vector<Point> pts(s.points.begin(), s.points.begin() + std::min<size_t>(s.size(), 50));
        cloudSeeds(stem, pts);
      }
    }
    for (const auto& e : fs::directory_iterator(data / "images")) {
      const std::string ext = e.path().extension().string();
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") imageSeeds(e.path());
    }
    for (const auto& e : fs::directory_iterator(data / "calib"))
      if (e.path().extension() == ".yaml") fs::copy_file(e.path(), dir("calib_yaml") / e.path().filename(), fs::copy_options::overwrite_existing);
    for (const auto& e : fs::directory_iterator(data / "models"))
      if (e.path().extension() == ".model")  // the shipped object classifier is an OvO model, the others ground models
        fs::copy_file(e.path(), dir(e.path().stem() == "object" ? "ovo_models" : "ground_model") / e.path().filename(),
                      fs::copy_options::overwrite_existing);
    visualModelSeed();
    tumSeed();
    meshSeed();
  } catch (const std::exception& e) {
    std::cerr << "fuzz_seedgen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
