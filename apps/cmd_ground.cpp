// terramap ground INPUT --output OUT: label every point ground / non-ground / not classified.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap::app {

int cmdGround(int argc, char** argv) {
  cli::Args a("ground", "INPUT --output OUT [options]",
              "Labels every point of a LIDAR scan (KITTI .bin, .pcd, .ply): column minima, features\n"
              "f1..f8, linear SVM ground seeds, Delaunay TIN, then each point by its height above the\n"
              "TIN (Zhou et al. 2012 sec. 5 and 6.1). OUT by extension: .label (uint32 a point), .pcd\n"
              "or .ply (x y z intensity label). Labels: 1 ground, 0 non-ground, 2 not classified (NaN,\n"
              "(0,0,0) no-return, or outside the TIN hull by more than --hull-max-dist).\n"
              "Every pipeline setting below overrides the model's stored value.\n"
              "Writes OUT.params.yaml with the effective parameters.");
  a.positional("INPUT", "scan file (.bin, .pcd, .ply)");
  a.option("output", "OUT", "output labels (.label, .pcd or .ply)");
  a.option("model", "NAME|FILE", "ground model: shipped name (vehicle, airborne) or a model file", "vehicle");
  a.option("tin", "MESH.ply", "also write the TIN of the ground seeds as a PLY mesh");
  addGroundOverrideOptions(a);
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("output")) throw cli::UsageError("--output is required");
  const std::string in = a.positionals()[0], out = a.str("output");
  const std::string ext = lowerExt(out);
  if (ext != ".label" && ext != ".pcd" && ext != ".ply")
    throw cli::UsageError("--output must end in .label, .pcd or .ply, got '" + out + "'");

  Timer t;
  GroundModel model = loadGroundModel(a.str("model"));
  applyGroundOverrides(a, model.params);
  const double model_ms = t.lap();
  const Scan scan = io::readScan(in);
  const double read_ms = t.lap();
  Tin tin;
  GroundResult r = runGround(scan, model, a.has("tin") ? &tin : nullptr);
  if (r.status != Status::kOk) throw FileError(in, r.message);
  t.lap();
  if (ext == ".label") io::writeLabelFile(out, r.labels);
  else io::writeLabeledCloud(out, scan, r.labels);
  if (a.has("tin")) io::writeMeshPly(a.str("tin"), tin.vertices(), tin.triangles(), scan.origin);
  cli::ParamsYaml y;
  y.add("command", "ground");
  y.add("input", in);
  y.add("output", out);
  y.add("model", resolveModelPath(a.str("model")));
  y.add("model_name", model.name);
  describeGroundParams(model.params, y);
  writeParamsYaml(out, y);
  const double write_ms = t.lap();
  std::printf(
      "ground: %zu points (%zu not classified, %zu outside the TIN hull), %zu columns, %zu seeds -> %zu ground, %zu non-ground; "
      "%.2f ms (grid %.2f, features %.2f, svm %.2f, seeds %.2f, tin %.2f, label %.2f); read %.1f ms, model %.1f ms, write %.1f ms\n",
      r.points, r.unclassified, r.outside_hull, r.columns, r.seeds, r.ground, r.non_ground, r.total_ms, r.grid_ms,
      r.features_ms, r.classify_ms, r.seed_ms, r.tin_ms, r.label_ms, read_ms, model_ms, write_ms);
  return 0;
}

}  // namespace terramap::app
