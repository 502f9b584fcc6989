// Coloured labelled clouds (lib/io/color_cloud.hpp): PLY read back by terramap's reader, PCD
// loaded by PCL as pcl::PointXYZRGBL, atomic writes, bad extensions.
#include <gtest/gtest.h>

#include <filesystem>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "terramap/core/error.hpp"
#include "terramap/io/color_cloud.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

using namespace terramap;
namespace fs = std::filesystem;

namespace {
std::vector<io::ColorLabelPoint> sample() {
  std::vector<io::ColorLabelPoint> pts(5);
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i].x = 0.5f * float(i) - 1.25f;
    pts[i].y = -0.125f * float(i);
    pts[i].z = 3.0f + float(i);
    pts[i].r = uint8_t(10 + i);
    pts[i].g = uint8_t(200 - i);
    pts[i].b = uint8_t(i == 4 ? 255 : 3 * i);
    pts[i].label = uint32_t(i == 3 ? 255 : i);
  }
  return pts;
}
}  // namespace

TEST(ColorCloud, PlyRoundTripWithTerramapReaderAndPcl) {
  terramap::testing::TempDir dir("color_cloud_ply");
  const auto pts = sample();
  const std::string path = dir / "map.ply";
  io::writeColorLabelCloud(path, pts);
  // terramap's reader: x y z, and the uchar / uint properties as fields.
  const Scan scan = io::readScan(path);
  ASSERT_EQ(scan.size(), pts.size());
  const auto red = io::readScanField(path, "red"), blue = io::readScanField(path, "blue");
  const auto label = io::readScanField(path, "label");
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(scan.points[i].x, pts[i].x);
    EXPECT_EQ(scan.points[i].y, pts[i].y);
    EXPECT_EQ(scan.points[i].z, pts[i].z);
    EXPECT_EQ(red[i], pts[i].r);
    EXPECT_EQ(blue[i], pts[i].b);
    EXPECT_EQ(label[i], pts[i].label);
  }
  const auto back = io::readColorLabelCloud(path);
  ASSERT_EQ(back.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(back[i].g, pts[i].g);
    EXPECT_EQ(back[i].label, pts[i].label);
  }
  // PCL's PLY reader agrees.
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  ASSERT_EQ(pcl::io::loadPLYFile(path, cloud), 0);
  ASSERT_EQ(cloud.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(cloud[i].x, pts[i].x);
    EXPECT_EQ(cloud[i].r, pts[i].r);
    EXPECT_EQ(cloud[i].g, pts[i].g);
    EXPECT_EQ(cloud[i].b, pts[i].b);
  }
}

TEST(ColorCloud, PcdLoadsAsPclPointXYZRGBL) {
  terramap::testing::TempDir dir("color_cloud_pcd");
  const auto pts = sample();
  const std::string path = dir / "map.PCD";  // the extension in any case
  io::writeColorLabelCloud(path, pts);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(path, cloud), 0);
  ASSERT_EQ(cloud.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(cloud[i].x, pts[i].x);
    EXPECT_EQ(cloud[i].y, pts[i].y);
    EXPECT_EQ(cloud[i].z, pts[i].z);
    EXPECT_EQ(cloud[i].r, pts[i].r);
    EXPECT_EQ(cloud[i].g, pts[i].g);
    EXPECT_EQ(cloud[i].b, pts[i].b);
    EXPECT_EQ(cloud[i].label, pts[i].label);
  }
  const auto back = io::readColorLabelCloud(path);
  ASSERT_EQ(back.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(back[i].r, pts[i].r);
    EXPECT_EQ(back[i].b, pts[i].b);
    EXPECT_EQ(back[i].label, pts[i].label);
  }
}

TEST(ColorCloud, EmptyCloudIsAValidFile) {
  terramap::testing::TempDir dir("color_cloud_empty");
  io::writeColorLabelCloud(dir / "e.pcd", {});
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  ASSERT_EQ(reader.readHeader(dir / "e.pcd", blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
  io::writeColorLabelCloud(dir / "e.ply", {});
  EXPECT_NE(io::readTextFile(dir / "e.ply").find("element vertex 0\n"), std::string::npos);
}

TEST(ColorCloud, BadExtensionAndAtomicity) {
  terramap::testing::TempDir dir("color_cloud_bad");
  try {
    io::writeColorLabelCloud(dir / "map.txt", sample());
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("map.txt"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
  // A missing folder: FileError naming the target, nothing written.
  EXPECT_THROW(io::writeColorLabelCloud(dir / "no/such/map.ply", sample()), FileError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
  // An existing file is replaced as a whole.
  const std::string path = dir / "map.ply";
  io::writeColorLabelCloud(path, sample());
  auto two = sample();
  two.resize(2);
  io::writeColorLabelCloud(path, two);
  EXPECT_EQ(io::readScan(path).size(), 2u);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporaries left
}
