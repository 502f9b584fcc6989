// terramap view: the PCL-free scene code (colours, legends, frustums, camera, inputs), the PLY
// mesh reader, and the command run as a user would (off-screen screenshots under xvfb-run).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/viewer/scene.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"

namespace terramap::viewer {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

bool greenish(const Rgb& c) { return c[1] > c[0] + 40 && c[1] > c[2] + 40; }

Scan smallScan(bool intensity = true) {
  Scan s;
  s.has_intensity = intensity;
  s.points = {{0.f, 0.f, 0.f, 0.f},        // no-return: left out
              {1.f, 2.f, -1.5f, 0.1f},
              {2.f, 2.f, 0.5f, 0.5f},
              {3.f, 1.f, 2.5f, 0.9f},
              {4.f, 0.f, -1.4f, 0.2f}};
  return s;
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << path;
}

std::string slurpFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// ---------------------------------------------------------------- colours and legends

TEST(ViewerColors, GroundLabelsHaveDistinctNamedColours) {
  EXPECT_TRUE(greenish(labelColor(kGround)));
  EXPECT_FALSE(greenish(labelColor(kNonGround)));
  EXPECT_FALSE(greenish(labelColor(kUnclassified)));
  EXPECT_NE(labelColor(kGround), labelColor(kNonGround));
  EXPECT_NE(labelColor(kNonGround), labelColor(kUnclassified));
  EXPECT_EQ(labelName(kGround), "ground (1)");
  EXPECT_EQ(labelName(kNonGround), "non-ground (0)");
  EXPECT_EQ(labelName(kUnclassified), "not classified (2)");
  EXPECT_EQ(labelName(7), "label 7");
  EXPECT_EQ(labelColor(40), classColor(40));
}

TEST(ViewerColors, ClassColoursAreDeterministicAndDistinct) {
  std::set<Rgb> seen;
  for (uint32_t id = 0; id < 64; ++id) {
    EXPECT_EQ(classColor(id), classColor(id));
    seen.insert(classColor(id));
  }
  EXPECT_EQ(seen.size(), 64u);
  for (uint32_t id = 1; id < 64; ++id) EXPECT_NE(classColor(id), classColor(id + 1)) << id;
}

TEST(ViewerColors, RampClampsAndChanges) {
  EXPECT_EQ(rampColor(-3.0), rampColor(0.0));
  EXPECT_EQ(rampColor(7.0), rampColor(1.0));
  EXPECT_EQ(rampColor(std::nan("")), rampColor(0.0));
  EXPECT_NE(rampColor(0.0), rampColor(1.0));
  EXPECT_NE(rampColor(0.25), rampColor(0.75));
}

TEST(ViewerColors, RobustRangeIgnoresOutliersAndNaN) {
  std::vector<float> v;
  for (int i = 0; i < 100; ++i) v.push_back(float(i));
  v.push_back(1e6f);
  v.push_back(std::nanf(""));
  const auto r = robustRange(v, 0.02, 0.98);
  EXPECT_NEAR(r.first, 2.0, 1.0);
  EXPECT_NEAR(r.second, 97.0, 1.5);
  EXPECT_EQ(robustRange({}).first, 0.0);
  EXPECT_EQ(robustRange({std::nanf("")}).second, 0.0);
}

// ---------------------------------------------------------------- scene building

TEST(ViewerScene, LabelledCloudColoursAndLegends) {
  SceneInputs in;
  in.clouds.push_back({"a.bin", smallScan(), {1, 1, 0, 2, 1}});
  const ViewerScene s = buildScene(in);
  ASSERT_EQ(s.clouds.size(), 1u);
  const PointLayer& L = s.clouds[0];
  ASSERT_EQ(L.xyz.size(), 4u);  // the (0,0,0) no-return is left out
  EXPECT_FLOAT_EQ(L.xyz[0][2], -1.5f);
  for (int m = 0; m < kColorModes; ++m) {
    EXPECT_TRUE(s.available[size_t(m)]) << m;
    EXPECT_EQ(L.colors[size_t(m)].size(), 4u) << m;
  }
  EXPECT_EQ(L.colors[int(ColorBy::kLabel)][0], labelColor(1));
  EXPECT_EQ(L.colors[int(ColorBy::kLabel)][1], labelColor(0));
  EXPECT_EQ(L.colors[int(ColorBy::kLabel)][2], labelColor(2));
  EXPECT_EQ(L.colors[int(ColorBy::kClass)][1], classColor(0));
  // Heights: the lowest point is at the low end of the ramp, the highest at the high end.
  EXPECT_EQ(L.colors[int(ColorBy::kHeight)][0], rampColor(0.0));
  EXPECT_EQ(L.colors[int(ColorBy::kHeight)][2], rampColor(1.0));
  const auto& leg = s.legends[int(ColorBy::kLabel)];
  ASSERT_EQ(leg.size(), 3u);
  EXPECT_EQ(leg[0].text, "ground (1)");
  EXPECT_EQ(leg[0].rgb, labelColor(1));
  EXPECT_EQ(leg[1].text, "non-ground (0)");
  EXPECT_EQ(leg[2].text, "not classified (2)");
  const auto& cls = s.legends[int(ColorBy::kClass)];
  ASSERT_EQ(cls.size(), 3u);
  EXPECT_EQ(cls[0].text.rfind("class 1", 0), 0u) << cls[0].text;  // most frequent first
  EXPECT_EQ(s.legends[int(ColorBy::kHeight)].size(), 5u);
  EXPECT_EQ(s.legends[int(ColorBy::kHeight)].front().text, "z 2.50 m");
  EXPECT_EQ(s.legends[int(ColorBy::kHeight)].back().text, "z -1.50 m");
  EXPECT_LE(s.bbox_min[0], 1.f);
  EXPECT_GE(s.bbox_max[2], 2.5f);
}

TEST(ViewerScene, MissingLayersAreUnavailable) {
  SceneInputs in;
  in.clouds.push_back({"a.bin", smallScan(false), {}});
  const ViewerScene s = buildScene(in);
  EXPECT_FALSE(s.available[int(ColorBy::kLabel)]);
  EXPECT_FALSE(s.available[int(ColorBy::kClass)]);
  EXPECT_TRUE(s.available[int(ColorBy::kHeight)]);
  EXPECT_FALSE(s.available[int(ColorBy::kIntensity)]);
  EXPECT_TRUE(s.clouds[0].colors[int(ColorBy::kLabel)].empty());
  EXPECT_TRUE(s.legends[int(ColorBy::kIntensity)].empty());
  // One labelled and one unlabelled cloud: the second is grey and named in the legend.
  in.clouds.push_back({"b.bin", smallScan(), {1, 1, 1, 1, 1}});
  const ViewerScene t = buildScene(in);
  EXPECT_TRUE(t.available[int(ColorBy::kLabel)]);
  EXPECT_EQ(t.clouds[0].colors[int(ColorBy::kLabel)][0], noDataColor());
  EXPECT_EQ(t.clouds[1].colors[int(ColorBy::kLabel)][0], labelColor(1));
  EXPECT_EQ(t.legends[int(ColorBy::kLabel)].back().text, "no labels");
}

TEST(ViewerScene, LabelCountMustMatch) {
  SceneInputs in;
  in.clouds.push_back({"a.bin", smallScan(), {1, 0}});
  EXPECT_THROW(buildScene(in), Error);
}

TEST(ViewerScene, ClassLegendIsCappedAndSorted) {
  SceneInputs in;
  CloudInput c;
  c.name = "many.bin";
  for (uint32_t k = 0; k < 30; ++k)
    for (uint32_t r = 0; r <= k; ++r) {
      c.scan.points.push_back({float(k) + 1.f, float(r) + 1.f, 0.f, 0.f});
      c.labels.push_back((7u << 16) | (100 + k));  // instance bits above the class
    }
  in.clouds.push_back(c);
  const ViewerScene s = buildScene(in);
  const auto& e = s.legends[int(ColorBy::kClass)];
  ASSERT_EQ(e.size(), kMaxLegendEntries + 1);
  EXPECT_EQ(e[0].text.rfind("class 129 ", 0), 0u) << e[0].text;  // the largest class, instance bits dropped
  EXPECT_EQ(e.back().text, "+ 14 more classes");
  EXPECT_EQ(defaultColorBy(in), ColorBy::kClass);
}

TEST(ViewerScene, DefaultColouring) {
  SceneInputs in;
  EXPECT_EQ(defaultColorBy(in), ColorBy::kHeight);
  in.clouds.push_back({"a.bin", smallScan(), {}});
  EXPECT_EQ(defaultColorBy(in), ColorBy::kHeight);
  in.clouds[0].labels = {0, 1, 2, 1, 0};
  EXPECT_EQ(defaultColorBy(in), ColorBy::kLabel);
  in.clouds[0].labels[3] = 40;
  EXPECT_EQ(defaultColorBy(in), ColorBy::kClass);
  EXPECT_EQ(parseColorBy("intensity"), ColorBy::kIntensity);
  EXPECT_THROW(parseColorBy("rgb"), Error);
}

TEST(ViewerScene, MeshAndCloudShareTheViewFrame) {
  SceneInputs in;
  CloudInput c{"utm.pcd", smallScan(), {}};
  c.scan.origin = Eigen::Vector3d(500000.0, 4000000.0, 0.0);
  in.clouds.push_back(c);
  MeshInput m;
  m.name = "tin.ply";
  m.mesh.origin = Eigen::Vector3d(500010.0, 4000000.0, 0.0);
  m.mesh.vertices = {{0.f, 0.f, 1.f, 0.f}, {1.f, 0.f, 1.f, 0.f}, {0.f, 1.f, 1.f, 0.f}};
  m.mesh.triangles = {{{0, 1, 2}}};
  in.meshes.push_back(m);
  const ViewerScene s = buildScene(in);
  EXPECT_DOUBLE_EQ(s.origin[0], 500000.0);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_FLOAT_EQ(s.meshes[0].vertices[1][0], 11.f);  // 1 + (500010 - 500000)
  EXPECT_FLOAT_EQ(s.clouds[0].xyz[0][0], 1.f);
  in.meshes[0].mesh.triangles = {{{0, 1, 3}}};
  EXPECT_THROW(buildScene(in), Error);
}

TEST(ViewerScene, FrustumsAreSpreadAndPointForward) {
  SceneInputs in;
  TrajectoryInput t;
  t.name = "traj.txt";
  for (int i = 0; i < 100; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(i * 0.5, 0, 0);
    t.poses.push_back(T);
  }
  in.trajectories.push_back(t);
  ViewerScene s = buildScene(in);
  ASSERT_EQ(s.trajectories.size(), 1u);
  const TrajectoryLayer& L = s.trajectories[0];
  EXPECT_EQ(L.path.size(), 100u);
  ASSERT_GE(L.frustums.size(), 10u);
  ASSERT_LE(L.frustums.size(), kMaxFrustums);
  EXPECT_FLOAT_EQ(L.frustums.front().apex[0], 0.f);
  EXPECT_FLOAT_EQ(L.frustums.back().apex[0], 49.5f);  // the last pose has one
  for (const auto& c : L.frustums[0].corners) EXPECT_GT(c[2], 0.f);  // camera: +z forward
  in.trajectories[0].convention = PoseConvention::kLidar;
  s = buildScene(in);
  for (const auto& c : s.trajectories[0].frustums[0].corners) EXPECT_GT(c[0], 0.f);  // lidar: +x forward
  // Few poses: one frustum each.
  in.trajectories[0].poses.resize(5);
  EXPECT_EQ(buildScene(in).trajectories[0].frustums.size(), 5u);
}

// ---------------------------------------------------------------- camera

TEST(ViewerCamera, FitLooksDownAtTheData) {
  SceneInputs in;
  in.clouds.push_back({"a.bin", smallScan(), {}});
  const ViewerScene s = buildScene(in);
  const CameraPose c = fitCamera(s, 1.6);
  EXPECT_GT(c.eye[2], c.at[2]);
  EXPECT_LT(c.eye[0], c.at[0]);  // from -x
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(c.at[size_t(k)], s.bbox_min[size_t(k)] - 1e-3f);
    EXPECT_LE(c.at[size_t(k)], s.bbox_max[size_t(k)] + 1e-3f);
  }
  EXPECT_FLOAT_EQ(c.up[2], 1.f);
  // A far stray point does not move the view: robust bounds.
  SceneInputs in2 = in;
  for (int i = 0; i < 200; ++i) in2.clouds[0].scan.points.push_back({1.f + 0.01f * float(i), 2.f, 0.f, 0.f});
  SceneInputs in3 = in2;
  in3.clouds[0].scan.points.push_back({5000.f, 5000.f, 0.f, 0.f});
  const CameraPose a = fitCamera(buildScene(in2), 1.6), b = fitCamera(buildScene(in3), 1.6);
  EXPECT_NEAR(a.at[0], b.at[0], 0.5);
  EXPECT_NEAR(a.eye[2], b.eye[2], 2.0);
}

TEST(ViewerCamera, ParsesBothSyntaxes) {
  CameraPose c = parseCamera("-10,0,5,0,0,0,0,0,1");
  EXPECT_FLOAT_EQ(c.eye[0], -10.f);
  EXPECT_FLOAT_EQ(c.up[2], 1.f);
  EXPECT_EQ(c.clip_near, 0.0);
  int w = 0, h = 0;
  c = parseCamera("0.5,200/1,2,3/10,20,30/0,0,1/0.8575/1024,600/0,0", &w, &h);
  EXPECT_FLOAT_EQ(c.at[1], 2.f);
  EXPECT_FLOAT_EQ(c.eye[2], 30.f);
  EXPECT_DOUBLE_EQ(c.clip_far, 200.0);
  EXPECT_NEAR(c.fovy_deg, 0.8575 * 180.0 / M_PI, 1e-9);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 600);
  c = parseCamera("0.5,200/1,2,3/10,20,30/0,0,1");
  EXPECT_DOUBLE_EQ(c.fovy_deg, 30.0);
  for (const char* bad : {"1,2,3,4,5,6,7,8", "1,2,3,4,5,6,7,8,9,10", "0x1,0,0,1,1,1,0,0,1", "inf,0,0,1,1,1,0,0,1",
                          "0,0,0,0,0,0,0,0,1", "0,0,0,0,0,1,0,0,1", "1,,0,0,0,0,0,0,1", "0.5,200/1,2,3/10,20,30",
                          "0.5,200/1,2,3/10,20,30/0,0,1/4", "200,0.5/1,2,3/10,20,30/0,0,1",
                          "0.5,200/1,2,3/10,20,30/0,0,1/0.8/5,5"})
    EXPECT_THROW(parseCamera(bad), Error) << bad;
}

TEST(ViewerCamera, CamFileAndSize) {
  TempDir d("viewer_camfile");
  writeText(d / "v.cam", "0.5,200/1,2,3/10,20,30/0,0,1/0.5/800,600/0,0\n");
  int w = 0, h = 0;
  const CameraPose c = parseCamera(d / "v.cam", &w, &h);
  EXPECT_FLOAT_EQ(c.eye[0], 10.f);
  EXPECT_EQ(w, 800);
  try {
    parseCamera(d / "missing.cam");
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.cam"), std::string::npos);
  }
  parseSize("1280x800", w, h);
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 800);
  for (const char* bad : {"0x10", "1280", "1280x", "x800", "1e3x800", "-5x100", "100x100000", "100 x100", "0x10x10"})
    EXPECT_THROW(parseSize(bad, w, h), Error) << bad;
}

// ---------------------------------------------------------------- mesh reader and inputs

TEST(ViewerInputs, MeshPlyRoundTrip) {
  TempDir d("viewer_mesh");
  const std::vector<Point> v = {{0.f, 0.f, 1.f, 0.f}, {2.f, 0.f, 1.5f, 0.f}, {0.f, 3.f, 0.5f, 0.f}, {2.f, 3.f, 1.f, 0.f}};
  const std::vector<std::array<uint32_t, 3>> t = {{{0, 1, 2}}, {{1, 3, 2}}};
  io::writeMeshPly(d / "m.ply", v, t, Eigen::Vector3d(100.5, 200.25, 3.0));
  const io::Mesh m = io::readMeshPly(d / "m.ply");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_FLOAT_EQ(m.vertices[1].z, 1.5f);
  EXPECT_EQ(m.triangles[1][1], 3u);
  EXPECT_DOUBLE_EQ(m.origin.x(), 100.5);
  EXPECT_DOUBLE_EQ(m.origin.y(), 200.25);
  EXPECT_TRUE(io::plyHasFaces(d / "m.ply"));
  EXPECT_EQ(classifyInput(d / "m.ply"), InputKind::kMesh);
}

TEST(ViewerInputs, MeshPlyAsciiQuadsAndErrors) {
  TempDir d("viewer_mesh_ascii");
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
                           "property double z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
                           "end_header\n";
  writeText(d / "quad.ply", head + "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n");
  const io::Mesh m = io::readMeshPly(d / "quad.ply");
  ASSERT_EQ(m.triangles.size(), 2u);  // the quad as a fan
  EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{{0, 2, 3}}));
  auto expectFileError = [&](const std::string& name, const std::string& body, const std::string& what) {
    writeText(d / name, body);
    try {
      io::readMeshPly(d / name);
      ADD_FAILURE() << name << ": no throw";
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(d / name, 0), 0u) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  };
  expectFileError("index.ply", head + "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n3 0 1 4\n", "out of range");
  expectFileError("short.ply", head + "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n3 0 1\n", "truncated");
  expectFileError("two.ply", head + "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n2 0 1\n", "has 2 vertices");
  expectFileError("hex.ply", head + "0x1 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n3 0 1 2\n", "bad number");
  expectFileError("huge.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n",
                  "more than the file holds");
  expectFileError("cloud.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
                  "no faces");
  expectFileError("notply.ply", "hello\n", "not a valid PLY file (first line is not 'ply')");
  // A labelled cloud .ply (no faces) is a cloud, not a mesh.
  Scan s = smallScan();
  io::writeLabeledCloud(d / "cloud_l.ply", s, {1, 1, 0, 2, 1});
  EXPECT_FALSE(io::plyHasFaces(d / "cloud_l.ply"));
  EXPECT_EQ(classifyInput(d / "cloud_l.ply"), InputKind::kCloud);
}

TEST(ViewerInputs, MeshPlyDamagedFilesThrowFileErrorOnly) {
  TempDir d("viewer_mesh_damaged");
  const std::vector<Point> v = {{0.f, 0.f, 1.f, 0.f}, {2.f, 0.f, 1.5f, 0.f}, {0.f, 3.f, 0.5f, 0.f}, {2.f, 3.f, 1.f, 0.f}};
  io::writeMeshPly(d / "m.ply", v, {{{0, 1, 2}}, {{1, 3, 2}}});
  const std::string good = slurpFile(d / "m.ply");
  size_t ok = 0, refused = 0;
  auto check = [&](const std::string& bytes) {
    writeText(d / "x.ply", bytes);
    try {
      const io::Mesh m = io::readMeshPly(d / "x.ply");
      ++ok;
      EXPECT_FALSE(m.triangles.empty());
      for (const auto& t : m.triangles)
        for (uint32_t k : t) ASSERT_LT(k, m.vertices.size());
    } catch (const FileError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  for (size_t n = 0; n < good.size(); ++n) check(good.substr(0, n));  // every truncation
  EXPECT_EQ(ok, 0u);  // a cut file never passes as a mesh
  std::mt19937 rng(7);
  for (int i = 0; i < 400; ++i) {
    std::string b = good;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] = char(rng() & 0xFF);
    check(b);
  }
  EXPECT_GT(refused, good.size());
}

// Found by fuzz_mesh: header words with control bytes are quoted cleaned (one-line message), and
// an element without properties (its records hold no data) is skipped whatever its count instead
// of being looped over 2^64 times.
TEST(ViewerInputs, MeshPlyHostileHeaderWordsAndEmptyElements) {
  TempDir d("viewer_mesh_hostile");
  const std::string tail = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  for (const std::string& word : {std::string("co\x01\x00x", 5), std::string("\x7f"), std::string(50, '\x1b')}) {
    writeText(d / "ctl.ply", "ply\nformat ascii 1.0\n" + word + " x\n" + tail);
    try {
      io::readMeshPly(d / "ctl.ply");
      ADD_FAILURE() << "no throw";
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("unknown header line '"), std::string::npos) << msg;
      for (const char c : msg) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << msg;
    }
  }
  writeText(d / "empty_elem.ply", "ply\nformat ascii 1.0\nelement junk 18446744073709551615\n" + tail);
  const io::Mesh m = io::readMeshPly(d / "empty_elem.ply");
  ASSERT_EQ(m.vertices.size(), 3u);
  ASSERT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.triangles[0], (std::array<uint32_t, 3>{{0, 1, 2}}));
}

// One PLY header parser: a header the cloud reader refuses, the mesh reader refuses with the same
// message (they were two parsers that accepted different headers).
TEST(ViewerInputs, MeshAndCloudReadersShareOnePlyHeaderParser) {
  TempDir d("viewer_one_ply_header");
  const std::string body = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::vector<std::pair<std::string, std::string>> headers = {
      {"ply\nelement vertex 3\nformat ascii 1.0\n", "element before the format line"},
      {"ply\nformat ascii 2.0\n", "is not '<type> 1.0'"},
      {"ply\nformat ascii 1.0\nformat ascii 1.0\n", "two format lines"},
      {"ply\nformat ascii 1.0\nelement face 0\nelement face 0\n", "two elements named 'face'"},
      {"ply\nformat ascii 1.0\nobj_info num_cols 3\n", "num_cols and num_rows must come together"},
  };
  for (const auto& [head, why] : headers) {
    const std::string f = d / "h.ply";
    writeText(f, head + body);
    std::string mesh_msg, cloud_msg;
    try {
      io::readMeshPly(f);
    } catch (const FileError& e) {
      mesh_msg = e.what();
    }
    try {
      io::readScan(f);
    } catch (const FileError& e) {
      cloud_msg = e.what();
    }
    EXPECT_NE(mesh_msg.find("not a valid PLY file (" ), std::string::npos) << mesh_msg;
    EXPECT_NE(mesh_msg.find(why), std::string::npos) << mesh_msg;
    EXPECT_EQ(mesh_msg, cloud_msg);
  }
  // The origin comment writeMeshPly leaves is read back through the shared header.
  io::writeMeshPly(d / "o.ply", {{0.f, 0.f, 0.f, 0.f}, {1.f, 0.f, 0.f, 0.f}, {0.f, 1.f, 0.f, 0.f}}, {{{0, 1, 2}}},
                   Eigen::Vector3d(512000.25, 5403000.5, 300.0));
  const io::Mesh m = io::readMeshPly(d / "o.ply");
  EXPECT_EQ(m.origin, Eigen::Vector3d(512000.25, 5403000.5, 300.0));
}

TEST(ViewerInputs, TrajectoriesAndKinds) {
  TempDir d("viewer_traj");
  writeText(d / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 2.5 0 1 0 0 0 0 1 0.1\n");
  const auto p = readKittiPoses(d / "poses.txt");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].translation().x(), 2.5);
  EXPECT_DOUBLE_EQ(p[1].translation().z(), 0.1);
  EXPECT_EQ(classifyInput(d / "poses.txt"), InputKind::kKittiPoses);
  writeText(d / "tum.txt", "# timestamp tx ty tz qx qy qz qw\n0.0 1 2 3 0 0 0 1\n0.1 1 2 3.5 0 0 0 1\n");
  EXPECT_EQ(classifyInput(d / "tum.txt"), InputKind::kTumTrajectory);
  for (const char* bad : {"2 0 0 0 0 1 0 0 0 0 1 0\n", "1 0 0 0 0 1 0 0 0 0 1\n", "1 0 0 0 0 1 0 0 0 0 1 0",
                          "1 0 0 0 0 1 0 0 0 0 1 nan\n", ""}) {
    writeText(d / "bad.txt", bad);
    EXPECT_THROW(readKittiPoses(d / "bad.txt"), FileError) << bad;
  }
  writeText(d / "odd.txt", "1 2 3\n");
  EXPECT_THROW(classifyInput(d / "odd.txt"), FileError);
  EXPECT_THROW(classifyInput(d / "x.xyz"), FileError);
  EXPECT_EQ(classifyInput(TERRAMAP_SOURCE_DIR "/data/scans/kitti00_000000.bin"), InputKind::kCloud);
  // Everything through loadInputs.
  const SceneInputs in = loadInputs({d / "poses.txt", d / "tum.txt"}, {});
  ASSERT_EQ(in.trajectories.size(), 2u);
  EXPECT_EQ(in.trajectories[0].convention, PoseConvention::kLidar);
  EXPECT_EQ(in.trajectories[1].convention, PoseConvention::kCamera);
  EXPECT_NEAR(in.trajectories[1].poses[1].translation().z(), 3.5, 1e-12);
}

TEST(ViewerInputs, LabelsFromFileOrField) {
  TempDir d("viewer_labels");
  const Scan s = smallScan();
  io::writeBin(d / "s.bin", s);
  io::writeLabelFile(d / "s.label", {1, 1, 0, 2, 1});
  io::writeLabelFile(d / "short.label", {1, 1});
  io::writeLabeledCloud(d / "s.pcd", s, {0, 1, 1, 1, 2});
  io::writeLabeledCloud(d / "plain.pcd", s, {});
  SceneInputs in = loadInputs({d / "s.bin", d / "s.pcd", d / "plain.pcd"}, {d / "s.label"});
  ASSERT_EQ(in.clouds.size(), 3u);
  EXPECT_EQ(in.clouds[0].labels, (std::vector<uint32_t>{1, 1, 0, 2, 1}));
  EXPECT_EQ(in.clouds[1].labels, (std::vector<uint32_t>{0, 1, 1, 1, 2}));  // the label field
  EXPECT_TRUE(in.clouds[2].labels.empty());
  try {
    loadInputs({d / "s.bin"}, {d / "short.label"});
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(d / "short.label", 0), 0u) << e.what();
  }
  EXPECT_THROW(loadInputs({d / "s.bin"}, {d / "s.label", d / "s.label"}), Error);
  EXPECT_THROW(loadInputs({d / "missing.bin"}, {}), FileError);
}

// ---------------------------------------------------------------- the command

using terramap::testing::CliRun;
using terramap::testing::slurp;

/// Runs `PREFIX terramap ARGS` in `dir` (PREFIX e.g. xvfb()).
CliRun run(const TempDir& dir, const std::string& args, const std::string& prefix = "") {
  return terramap::testing::runShell(dir, prefix + " '" TERRAMAP_EXE "' " + args);
}

bool haveXvfbRun() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }
bool haveModule() { return fs::exists(TERRAMAP_BINARY_DIR "/lib/libterramap_viewer.so"); }

/// xvfb-run with a display number of this process's own (ctest runs test cases in parallel, and
/// two `xvfb-run -a` starting together can pick the same free number).
/// Under the sanitizer build, leak checking is off for the rendering process only: Mesa's
/// software GL driver (dlopen'ed and unloaded by libGL) leaves 112 bytes behind that LeakSanitizer
/// reports against an unknown module; terramap's own code is leak-checked by every other test.
std::string xvfb() {
  return "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" xvfb-run -a -n " +
         std::to_string(100 + getpid() % 3000);
}

#define TERRAMAP_REQUIRE_XVFB()                                                                     \
  if (!haveModule()) GTEST_SKIP() << "the viewer module is not built (PCL visualization missing)"; \
  if (!haveXvfbRun()) GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb); no off-screen X display"

int countPixels(const cv::Mat& bgr, bool (*pred)(int r, int g, int b)) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += pred(p[2], p[1], p[0]) ? 1 : 0;
    }
  return n;
}

int distinctColours(const cv::Mat& bgr) {
  std::set<uint32_t> s;
  for (int y = 0; y < bgr.rows; y += 3)
    for (int x = 0; x < bgr.cols; x += 3) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      s.insert(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16);
    }
  return int(s.size());
}

const std::string kKitti = TERRAMAP_SOURCE_DIR "/data/scans/kitti00_000000.bin";
const std::string kRellis = TERRAMAP_SOURCE_DIR "/data/scans/rellis3d_000104.bin";

TEST(ViewCli, ExecutableDoesNotLinkVtk) {
  if (std::system("command -v ldd > /dev/null 2>&1") != 0) GTEST_SKIP() << "ldd is not installed";
  TempDir d("viewcli_ldd");
  const std::string cmd = "ldd '" TERRAMAP_EXE "' > '" + (d / "ldd.txt") + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string libs = slurp(d / "ldd.txt");
  ASSERT_NE(libs.find("libc.so"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("vtk"), std::string::npos) << "terramap links VTK at load time:\n" << libs;
  EXPECT_EQ(libs.find("pcl_visualization"), std::string::npos) << libs;
}

TEST(ViewCli, ScreenshotOfGroundLabels) {
  TERRAMAP_REQUIRE_XVFB();
  TempDir d("viewcli_shot");
  const CliRun g = run(d, "ground '" + kKitti + "' --output k.label");
  ASSERT_EQ(g.code, 0) << g.err;
  const CliRun r = run(d, "view '" + kKitti + "' --labels k.label --size 640x400 --screenshot shot.png", xvfb());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("colour by label"), std::string::npos) << r.out;
  const cv::Mat img = io::readColorImage(d / "shot.png");
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 400);
  EXPECT_GT(distinctColours(img), 8);  // not a single colour
  // Ground points in the ground colour (green), non-ground in orange.
  const int green = countPixels(img, [](int r, int g, int b) {
    return std::abs(r - 70) < 25 && std::abs(g - 200) < 25 && std::abs(b - 90) < 25;
  });
  const int orange = countPixels(img, [](int r, int g, int b) {
    return std::abs(r - 235) < 25 && std::abs(g - 110) < 25 && std::abs(b - 60) < 25;
  });
  EXPECT_GT(green, 2000) << "ground pixels";
  EXPECT_GT(orange, 200) << "non-ground pixels";
  // The same colours by height: no label green left apart from the legend-free ramp.
  const CliRun h = run(d, "view '" + kKitti + "' --labels k.label --color-by height --size 320x200 --screenshot h.png",
                       xvfb());
  ASSERT_EQ(h.code, 0) << h.err;
  const cv::Mat hi = io::readColorImage(d / "h.png");
  EXPECT_EQ(hi.cols, 320);
  EXPECT_EQ(hi.rows, 200);
  EXPECT_GT(distinctColours(hi), 8);
}

TEST(ViewCli, ScreenshotWithTinAndTrajectory) {
  TERRAMAP_REQUIRE_XVFB();
  TempDir d("viewcli_tin");
  const CliRun g = run(d, "ground '" + kRellis + "' --output r.pcd --tin tin.ply");
  ASSERT_EQ(g.code, 0) << g.err;
  std::vector<io::StampedPose> poses;
  for (int i = 0; i < 30; ++i) {
    io::StampedPose p;
    p.stamp = 0.1 * i;
    p.T_world_cam.translation() = Eigen::Vector3d(-10.0 + i, 0.0, 2.0);
    poses.push_back(p);
  }
  io::writeTumTrajectory(d / "traj.txt", poses);
  const CliRun r = run(d, "view r.pcd tin.ply traj.txt --size 800x500 --screenshot t.png", xvfb());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("triangles, 1 trajectories"), std::string::npos) << r.out;
  const cv::Mat img = io::readColorImage(d / "t.png");
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 500);
  // The TIN (sand surface, blended) and the trajectory (yellow) both show.
  const int sand = countPixels(img, [](int r, int g, int b) { return r > 90 && g > 80 && b > 45 && r > b + 25 && g > b + 20 && std::abs(r - g) < 30; });
  const int yellow = countPixels(img, [](int r, int g, int b) { return r > 220 && g > 170 && g < 235 && b < 60; });
  EXPECT_GT(sand, 5000) << "TIN pixels";
  EXPECT_GT(yellow, 50) << "trajectory pixels";
  const int green = countPixels(img, [](int r, int g, int b) {
    return std::abs(r - 70) < 25 && std::abs(g - 200) < 25 && std::abs(b - 90) < 25;
  });
  EXPECT_GT(green, 1000) << "ground pixels";

  // The keys, pressed before the first frame: t hides the TIN, p the trajectory, 2 colours by
  // class (no ground green left), h prints the help, c the camera.
  const CliRun k = run(d, "view r.pcd tin.ply traj.txt --size 800x500 --keys tp2hc --screenshot k.png", xvfb());
  ASSERT_EQ(k.code, 0) << k.err;
  EXPECT_NE(k.out.find("1 / 2 / 3 / 4   colour by label / class / height / intensity"), std::string::npos) << k.out;
  EXPECT_NE(k.out.find("--camera="), std::string::npos) << k.out;
  const cv::Mat ki = io::readColorImage(d / "k.png");
  EXPECT_LT(countPixels(ki, [](int r, int g, int b) { return r > 90 && g > 80 && b > 45 && r > b + 25 && g > b + 20 && std::abs(r - g) < 30; }),
            sand / 20) << "TIN still drawn";
  EXPECT_EQ(countPixels(ki, [](int r, int g, int b) { return r > 220 && g > 170 && g < 235 && b < 60; }), 0)
      << "trajectory still drawn";
  EXPECT_LT(countPixels(ki, [](int r, int g, int b) {
              return std::abs(r - 70) < 25 && std::abs(g - 200) < 25 && std::abs(b - 90) < 25;
            }),
            green / 10)
      << "still coloured by label";
  // The printed camera reproduces the view.
  const size_t at = k.out.find("--camera=");
  const std::string cam = k.out.substr(at, k.out.find('\n', at) - at);
  const CliRun c = run(d, "view r.pcd tin.ply traj.txt --size 800x500 '" + cam + "' --screenshot c.png", xvfb());
  ASSERT_EQ(c.code, 0) << c.err;
  const cv::Mat ci = io::readColorImage(d / "c.png");
  cv::Mat diff;
  cv::absdiff(ci, img, diff);
  EXPECT_LT(cv::norm(diff, cv::NORM_L1) / double(diff.total()), 2.0) << cam;
  // w twice is the surface again, r the starting view: the first picture.
  const CliRun w = run(d, "view r.pcd tin.ply traj.txt --size 800x500 --keys wwr --screenshot w.png", xvfb());
  ASSERT_EQ(w.code, 0) << w.err;
  cv::absdiff(io::readColorImage(d / "w.png"), img, diff);
  EXPECT_LT(cv::norm(diff, cv::NORM_L1) / double(diff.total()), 0.5);
  const CliRun w1 = run(d, "view r.pcd tin.ply traj.txt --size 800x500 --keys w --screenshot w1.png", xvfb());
  ASSERT_EQ(w1.code, 0) << w1.err;
  cv::absdiff(io::readColorImage(d / "w1.png"), img, diff);
  EXPECT_GT(cv::norm(diff, cv::NORM_L1) / double(diff.total()), 2.0) << "w changed nothing";
}

TEST(ViewCli, BadInputOneLineNamingTheFile) {
  TempDir d("viewcli_bad");
  CliRun r = run(d, "view missing.bin --screenshot x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.bin"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "x.png"));
  // A labels file whose count differs from the scan.
  io::writeLabelFile(d / "short.label", {1, 0, 1});
  r = run(d, "view '" + kKitti + "' --labels short.label --screenshot x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("short.label: 3 labels, scan has 124668"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "x.png"));
  // A broken mesh.
  writeText(d / "bad_tin.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                               "0 0 0\n3 0 0 7\n");
  r = run(d, "view '" + kKitti + "' bad_tin.ply --screenshot x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad_tin.ply: face 0: vertex index 7 out of range"), std::string::npos) << r.err;
}

TEST(ViewCli, UsageErrors) {
  TempDir d("viewcli_usage");
  for (const std::string& args :
       {std::string("view"), "view '" + kKitti + "' --color-by rgb", "view '" + kKitti + "' --size 0x0",
        "view '" + kKitti + "' --point-size 0", "view '" + kKitti + "' --camera 1,2,3",
        "view '" + kKitti + "' --screenshot x.jpg", "view '" + kKitti + "' --color-by label",
        "view '" + kKitti + "' --labels a.label --labels b.label", "view '" + kKitti + "' --bogus",
        "view '" + kKitti + "' --keys 9"}) {
    const CliRun r = run(d, args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  const CliRun h = run(d, "view --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--screenshot"), std::string::npos);
}

TEST(ViewCli, NoDisplayIsAClearError) {
  if (!haveModule()) GTEST_SKIP() << "the viewer module is not built (PCL visualization missing)";
  TempDir d("viewcli_nodisplay");
  const CliRun r = run(d, "view '" + kKitti + "' --screenshot x.png", "env -u DISPLAY");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "x.png"));
}

}  // namespace
}  // namespace terramap::viewer
