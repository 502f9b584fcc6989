// consumer SCAN.pcd [MODEL]: reads a scan, keeps the lowest point of every 0.5 m column with
// the PCL filter terramap::ColumnMinFilter, then labels every point with the ground pipeline
// (the installed airborne model unless MODEL names another model file).
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <exception>
#include <string>

#include "terramap/core/types.hpp"
#include "terramap/filters/column_min_filter.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: consumer SCAN.pcd [MODEL]\n");
    return 2;
  }
  const std::string model_path = argc > 2 ? argv[2] : TERRAMAP_MODELS_DIR "/airborne.model";
  try {
    const terramap::Scan scan = terramap::io::readScan(argv[1]);

    // The PCL side: a pcl::PointCloud through a pcl::FilterIndices plugin.
    pcl::PointCloud<pcl::PointXYZI>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZI>);
    cloud->reserve(scan.size());
    for (const terramap::Point& p : scan.points) {
      pcl::PointXYZI q;
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
      q.intensity = p.intensity;
      cloud->push_back(q);
    }
    terramap::ColumnMinFilter<pcl::PointXYZI> filter;
    filter.setInputCloud(cloud);
    filter.setColumnSize(0.5);
    pcl::Indices minima;
    filter.filter(minima);
    std::printf("points: %zu\ncolumn minima (0.5 m): %zu\n", cloud->size(), minima.size());

    // The ground pipeline with a model file.
    const terramap::GroundModel model = terramap::GroundModel::deserialize(terramap::io::readTextFile(model_path));
    terramap::GroundEstimator estimator(model);
    const terramap::GroundResult& r = estimator.run(scan);
    if (r.status != terramap::Status::kOk) {
      std::fprintf(stderr, "consumer: %s: %s\n", argv[1], r.message.c_str());
      return 1;
    }
    std::printf("model: %s (%s)\nground: %zu\nnon-ground: %zu\nnot classified: %zu\nseeds: %zu\n",
                model.name.c_str(), model_path.c_str(), r.ground, r.non_ground, r.unclassified, r.seeds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
