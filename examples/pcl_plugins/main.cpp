// pcl_plugins CLOUD.pcd [MODEL]: a pcl::PointCloud<pcl::PointXYZ> read with pcl::io, then the
// PCL plugins of terramap on it, as a PCL user calls pcl::GridMinimum, pcl::FPFHEstimation and
// pcl::ProgressiveMorphologicalFilter:
//   terramap::ColumnMinFilter<PointT>          (pcl::FilterIndices) the lowest point of every column;
//   terramap::GroundFeatureEstimation<PointT>  (pcl::Feature) f1..f8 of those minima, a
//                                              pcl::PointCloud<terramap::GroundFeatureSignature>;
//   terramap::GroundSegmentation<PointT>       (pcl::PCLBase) the indices of the ground points.
// (pcl_rgbd_registration, beside it, shows terramap::RgbdRegistration, a pcl::Registration.)
// MODEL: a ground model file (default: the installed airborne model).
#include <pcl/filters/extract_indices.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <exception>
#include <string>

#include "terramap/features/ground_feature_estimation.hpp"
#include "terramap/filters/column_min_filter.hpp"
#include "terramap/filters/ground_segmentation.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: pcl_plugins CLOUD.pcd [MODEL]\n");
    return 2;
  }
  const std::string model_path = argc > 2 ? argv[2] : TERRAMAP_MODELS_DIR "/airborne.model";
  try {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    if (pcl::io::loadPCDFile(argv[1], *cloud) != 0) {
      std::fprintf(stderr, "pcl_plugins: %s: not a PCD file PCL can read\n", argv[1]);
      return 1;
    }
    // Airborne scans come in UTM: coordinates of 1e5-1e6 m lose their centimetres in float, so
    // PCL users shift them first (terramap::io::readScan does this itself).
    if (!cloud->empty()) {
      const pcl::PointXYZ o = (*cloud)[0];
      for (auto& p : *cloud) p.x -= o.x, p.y -= o.y, p.z -= o.z;
    }

    terramap::ColumnMinFilter<pcl::PointXYZ> minima_filter;
    minima_filter.setInputCloud(cloud);
    minima_filter.setColumnSize(1.0);
    pcl::Indices minima;
    minima_filter.filter(minima);

    // f1..f8 of those minima (pcl::Feature: one output point per index, NaN where not computed).
    terramap::GroundFeatureEstimation<pcl::PointXYZ> features;
    features.setInputCloud(cloud);
    terramap::ColumnGridParams grid;
    grid.cell_size = 1.0;
    features.setColumnParams(grid);
    features.setIndices(std::make_shared<pcl::Indices>(minima));
    pcl::PointCloud<terramap::GroundFeatureSignature> f;
    features.compute(f);
    double f1_sum = 0;  // f1 (eq. 6): how many of a column's 8 neighbour columns hold points
    for (const auto& row : f) f1_sum += row.features[0];

    terramap::GroundSegmentation<pcl::PointXYZ> seg;
    seg.setModel(terramap::GroundModel::deserialize(terramap::io::readTextFile(model_path)));
    seg.setInputCloud(cloud);
    pcl::Indices ground;
    seg.extract(ground);

    // The ground points as a cloud of their own, with PCL's ExtractIndices.
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    extract.setInputCloud(cloud);
    extract.setIndices(std::make_shared<pcl::Indices>(ground));
    pcl::PointCloud<pcl::PointXYZ> ground_cloud;
    extract.filter(ground_cloud);

    const terramap::GroundResult& r = seg.getResult();
    std::printf("points: %zu\ncolumn minima (1 m): %zu\nground features: %zu rows of %d (%s), mean f1 %.2f occupied neighbour columns\n"
                "ground: %zu (%zu in the extracted cloud)\nnon-ground: %zu\nnot classified: %zu\nmodel: %s\n",
                cloud->size(), minima.size(), f.size(), terramap::GroundFeatureSignature::descriptorSize(),
                f.is_dense ? "dense" : "with NaN", f.empty() ? 0.0 : f1_sum / double(f.size()), ground.size(),
                ground_cloud.size(), r.non_ground, r.unclassified, seg.getModel().name.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcl_plugins: %s\n", e.what());
    return 1;
  }
}
