// terramap ground INPUT --output OUT: label every point ground / non-ground / not classified.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "batch.hpp"
#include "batch_args.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/io/ros_messages.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap::app {

namespace {

/// Fewer columns than this: not a LIDAR scan of the ground around a vehicle (a camera frame's
/// metre or two, or a cloud in another unit than metres).
constexpr size_t kFewColumns = 100;

std::string metres(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g m", v);
  return b;
}

/// What makes the cloud unlike the z-up LIDAR scan the pipeline expects, each with its likely
/// cause: an organised cloud (a camera / depth frame), too few columns, more vertical than
/// horizontal extent (in the frame the pipeline sees: after --up).
std::vector<std::string> cloudWarnings(const Scan& scan, const GroundParams& P, bool up_given, const GroundResult& r) {
  std::vector<std::string> w;
  const std::string up = toString(P.up);
  if (scan.rows > 1 && !up_given)
    w.push_back("organised as " + std::to_string(scan.size() / scan.rows) + " x " + std::to_string(scan.rows) +
                " points, like a camera / depth frame: ground expects a z-up LIDAR scan; a camera's cloud (x right, "
                "y down, z forward) needs --up -y");
  Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const Eigen::Matrix3f R = upRotation(P.up);
  for (const Point& p : scan.points) {
    if (isInvalid(p)) continue;
    const Eigen::Array3d q = (R * Eigen::Vector3f(p.x, p.y, p.z)).cast<double>().array();
    lo = lo.min(q);
    hi = hi.max(q);
  }
  if (!(hi.x() >= lo.x())) return w;  // no valid point: the pipeline's own error says so
  const Eigen::Array3d ext = hi - lo;
  const std::string across = metres(ext.x()) + " x " + metres(ext.y());
  if (r.columns > 0 && r.columns < kFewColumns)
    w.push_back("spans only " + std::to_string(r.columns) + " columns of " + metres(P.grid.cell_size) + " (" + across +
                " across): a LIDAR scan spans thousands; a close-range camera frame, or a cloud not in metres?");
  if (ext.z() > std::max(ext.x(), ext.y()))
    w.push_back("its vertical extent (" + metres(ext.z()) + " along " + (up == "z" ? std::string("z") : up + ", the up axis") +
                ") is larger than its horizontal one (" + across + "): is " + up + " really up? (a camera frame is y down, " +
                "z forward: --up -y)");
  return w;
}

}  // namespace

cli::Args groundArgs() {
  cli::Args a("ground", "INPUT --output OUT [options]",
              "Labels every point of a LIDAR scan (KITTI .bin, .pcd, .ply, LAS / LAZ): column minima, features\n"
              "f1..f8, linear SVM ground seeds, Delaunay TIN, then each point by its height above the\n"
              "TIN (Zhou et al. 2012 sec. 5 and 6.1). OUT by extension: .label (uint32 a point), .pcd\n"
              "or .ply (x y z intensity label). Labels: 1 ground, 0 non-ground, 2 not classified (NaN,\n"
              "(0,0,0) no-return, or outside the TIN hull by more than --hull-max-dist).\n"
              "Every pipeline setting below overrides the model's stored value.\n"
              "Writes OUT.params.yaml with the effective parameters.");
  a.positional("INPUT", "scan file (.bin, .pcd, .ply, .las, .laz), or a folder of them (batch: OUT and MESH must then hold {stem}), "
                        "or a bag (ROS 1 .bag, ROS 2 folder, .mcap) with --topic (batch: OUT and MESH hold {index} or {stamp})");
  a.option("output", "OUT", "output labels (.label, .pcd, .ply, or .las: the input's points with ASPRS classification 2 ground / 1 other, a LAZ input decompressed; "
                            ".laz: the same compressed, from a LAS / LAZ input); in batch mode a name with {stem}, e.g. out/{stem}.label; "
                            "over a bag topic {index} (the message's rank, 6 digits) or {stamp} (its header stamp in ns), and a .pcd / .ply / .las keeps every field of the message (LAS: as extra bytes)");
  a.option("topic", "T", "a bag's sensor_msgs/PointCloud2 topic: every message is a scan (see terramap bag-info)");
  a.option("message", "N", "with --topic: only the topic's message N (its rank, 0 first); without it OUT must hold {index} or {stamp} unless the topic has one message");
  a.option("model", "NAME|FILE", "ground model: shipped name (vehicle, airborne) or a model file", "vehicle");
  a.option("tin", "MESH.ply", "also write the TIN of the ground seeds as a PLY mesh");
  a.option("buffer", "B",
           "tiles (LAS / LAZ): run each tile with the points of its neighbours, the other .las / .laz files of its "
           "folder, within B m of its header bounds (neighbours found from their headers); only the tile's own points "
           "are labelled and written. Use at least the SMRF window (airborne: 18 m) and the densify cell (20 m)");
  addUnitsOption(a);
  addGroundOverrideOptions(a, false);
  addBatchOptions(a);
  return a;
}


int cmdGround(int argc, char** argv) {
  cli::Args a = groundArgs();
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("output")) throw cli::UsageError("--output is required");
  const std::string in = a.positionals()[0], out = a.str("output");
  const bool is_bag = a.has("topic") || io::isBag(in);
  if (a.has("message") && !a.has("topic")) throw cli::UsageError("--message needs --topic (a bag's PointCloud2 topic)");
  std::unique_ptr<io::Bag> bag;
  size_t message = 0;
  if (is_bag) {
    if (!a.has("topic")) {
      bag = io::openBag(in);
      std::string clouds;
      for (const io::BagConnection& c : bag->summary().connections)
        if (c.type == "sensor_msgs/PointCloud2" && clouds.find(" " + c.topic + ",") == std::string::npos) clouds += " " + c.topic + ",";
      throw cli::UsageError(in + " is a bag: give --topic T, its sensor_msgs/PointCloud2 topic (" +
                            (clouds.empty() ? std::string("it has none") : "it has" + clouds.substr(0, clouds.size() - 1)) + ")");
    }
    const std::string topic = a.str("topic");
    bag = io::openBag(in);
    io::requireTopic(*bag, topic, {"sensor_msgs/PointCloud2"}, "--topic");
    const size_t n = bag->messageCount(topic);
    const bool pattern = out.find_first_of("{}") != std::string::npos || (a.has("tin") && a.str("tin").find_first_of("{}") != std::string::npos);
    if (!a.has("message")) {
      if (pattern || n > 1) {
        if (!pattern)
          throw cli::UsageError("topic " + topic + " of " + in + " has " + std::to_string(n) +
                                " messages: --output must hold {index} or {stamp} (one output a message, e.g. 'out/{index}" +
                                lowerExt(out) + "'), or give --message N for one");
        std::vector<BagBatchMessage> msgs(n);
        for (size_t i = 0; i < n; ++i) msgs[i].index = i;
        if (out.find("{stamp}") != std::string::npos || (a.has("tin") && a.str("tin").find("{stamp}") != std::string::npos)) {
          const std::vector<uint64_t> st = io::topicHeaderStamps(*bag, topic);
          for (size_t i = 0; i < n && i < st.size(); ++i) msgs[i].stamp_ns = st[i];
        }
        bag.reset();
        return runBagBatch(a, in, topic, msgs, {"output", "tin"}, cmdGround);
      }
    } else {
      const long m = a.integer("message");
      if (m < 0) throw cli::UsageError("--message must be >= 0, got " + a.str("message"));
      message = size_t(m);
      if (pattern) throw cli::UsageError("--message N writes one output: --output must not hold a placeholder, got '" + out + "'");
    }
  } else {
    std::error_code dir_ec;
    if (std::filesystem::is_directory(in, dir_ec))
      return runFolderBatch(a, in, {".bin", ".pcd", ".ply", ".las", ".laz"}, "", {"output", "tin"}, cmdGround);
  }
  refuseBatchFlags(a);
  const std::string ext = lowerExt(out);
  if (ext != ".label" && ext != ".pcd" && ext != ".ply" && ext != ".las" && ext != ".laz")
    throw cli::UsageError("--output must end in .label, .pcd, .ply, .las or .laz, got '" + out + "'");
  if (ext == ".laz" && (is_bag || !io::isLasPath(in)))
    throw cli::UsageError("--output .laz needs a LAS / LAZ input (its classified copy, compressed); write .las for " + in);

  Timer t;
  const std::string model_path = resolveModelPath(a.str("model"));
  GroundModel model = loadGroundModel(model_path);
  applyGroundOverrides(a, model.params);
  // Every output is staged before anything is read: names are checked up front, and the outputs
  // change together or not at all.
  io::OutputSet outs;
  outs.protect(in);
  outs.protect(model_path);
  outs.stage(out);
  if (a.has("tin")) outs.stage(a.str("tin"));
  outs.stage(paramsYamlPath(out));
  const double model_ms = t.lap();
  io::PointCloud2Info cloud_info;
  std::vector<uint8_t> cloud_data;  // a bag message's point bytes: a .pcd / .ply keeps every field
  const io::CloudUnits units = resolveUnits(a, in, bool(bag));
  double buffer_m = -1;
  if (a.has("buffer")) {
    buffer_m = a.num("buffer");
    if (!(buffer_m >= 0) || !std::isfinite(buffer_m) || buffer_m > 1e5)
      throw cli::UsageError("--buffer must be a length in 0 .. 100000 m, got " + a.str("buffer"));
    if (bag || !io::isLasPath(in))
      throw cli::UsageError("--buffer needs LAS / LAZ tiles (their headers give the bounds), got " + in);
  }
  // The model's lengths are metres: the points are read in metres (the file's units scaled in
  // double, before the origin shift), and the outputs keep the file's own coordinates.
  const io::ReadOptions ro = readOptionsFor(units);
  const bool in_metres = ro.scale_xy == 1.0 && ro.scale_z == 1.0;
  io::BufferedTile tile;
  if (buffer_m >= 0) tile = io::readBufferedTile(in, buffer_m / units.horizontal.metres, ro);
  else tile.scan = bag ? io::readBagScan(*bag, a.str("topic"), message, &cloud_info, "--topic", &cloud_data) : io::readScan(in, ro);
  if (buffer_m < 0) tile.own = tile.scan.size();
  const Scan& scan = tile.scan;  // with --buffer: the tile's points, then its buffer's
  const double read_ms = t.lap();
  printUnitsNote("ground", in, units);
  Tin tin;
  GroundResult r = blameFile(in, [&] { return runGround(scan, model, a.has("tin") ? &tin : nullptr); });
  for (const std::string& w : cloudWarnings(scan, model.params, a.has("up"), r))
    std::fprintf(stderr, "terramap ground: %s: warning: %s\n", in.c_str(), w.c_str());
  if (r.status != Status::kOk) throw FileError(in, r.message);
  if (tile.own < scan.size()) {  // only the tile's own points are written
    r.labels.resize(tile.own);
    tile.scan.points.resize(tile.own);
  }
  t.lap();
  // A writer of coordinates (.pcd / .ply, or .las from a non-LAS input) gets them in the file's
  // own units: read again unscaled (only when the file is not in metres).
  Scan own_units;
  const bool writes_xyz = ext == ".pcd" || ext == ".ply" || (ext == ".las" && !io::isLasPath(in));
  if (!in_metres && writes_xyz && !bag) own_units = io::readScan(in);
  const Scan& out_scan = in_metres || !writes_xyz || bag ? scan : own_units;
  outs.write(out, [&](const std::string& f) {
    if (ext == ".label") io::writeLabelFile(f, r.labels);
    else if (ext == ".las" && !bag && io::isLasPath(in)) io::writeLasClassified(f, in, r.labels);  // every other byte kept
    else if (ext == ".laz") io::writeLazClassified(f, in, r.labels);  // the same, compressed
    else if (ext == ".las" && bag) io::writeLasPointCloud2(f, scan, cloud_info, cloud_data, r.labels);  // fields as extra bytes
    else if (ext == ".las") io::writeLas(f, out_scan, r.labels);
    else if (bag) io::writeLabeledPointCloud2(f, cloud_info, cloud_data, r.labels);
    else io::writeLabeledCloud(f, out_scan, r.labels);
  });
  if (a.has("tin"))
    outs.write(a.str("tin"), [&](const std::string& f) {
      // The TIN is in the z-up frame (--up) and in metres: written in the cloud's own frame and units.
      const Eigen::Matrix3f back = upRotation(model.params.up).transpose();
      const double h = units.horizontal.metres, vm = units.vertical.metres;
      std::vector<Point> v = tin.vertices();
      for (Point& p : v) {
        const Eigen::Vector3f q = back * Eigen::Vector3f(p.x, p.y, p.z);
        p.x = float(q.x() / h), p.y = float(q.y() / h), p.z = float(q.z() / vm);
      }
      const Eigen::Vector3d o(scan.origin.x() / h, scan.origin.y() / h, scan.origin.z() / vm);
      io::writeMeshPly(f, v, tin.triangles(), o);
    });
  cli::ParamsYaml y;
  y.add("command", "ground");
  y.add("input", in);
  if (bag) {
    y.add("topic", a.str("topic"));
    y.add("message", std::to_string(message));
    y.add("stamp_ns", std::to_string(cloud_info.stamp_ns));
    y.add("frame_id", cloud_info.frame_id);
  }
  y.add("output", out);
  if (a.has("tin")) y.add("tin", a.str("tin"));
  y.add("model", model_path);
  y.add("model_name", model.name);
  describeUnits(units, y);
  if (buffer_m >= 0) {
    y.add("buffer_m", a.str("buffer"));
    y.add("tile_points", std::to_string(tile.own));
    size_t taken = 0;
    std::string names;
    for (const auto& nb : tile.neighbours) {
      taken += nb.taken;
      names += (names.empty() ? "" : " ") + nb.path + ":" + std::to_string(nb.taken);
    }
    y.add("buffer_points", std::to_string(taken));
    y.add("neighbours", names.empty() ? std::string("none") : names);
    for (const std::string& c : tile.copies)
      std::fprintf(stderr, "terramap ground: %s: note: %s has the tile's bounds and point count: a copy, left out of the buffer\n",
                   in.c_str(), c.c_str());
  }
  describeGroundParams(model.params, y);
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  const double write_ms = t.lap();
  std::printf(
      "ground: %zu points (%zu not classified, %zu outside the TIN hull), %zu columns, %zu seeds -> %zu ground, %zu non-ground; "
      "%.2f ms (grid %.2f, features %.2f, svm %.2f, seeds %.2f, tin %.2f, label %.2f); read %.1f ms, model %.1f ms, write %.1f ms\n",
      r.points, r.unclassified, r.outside_hull, r.columns, r.seeds, r.ground, r.non_ground, r.total_ms, r.grid_ms,
      r.features_ms, r.classify_ms, r.seed_ms, r.tin_ms, r.label_ms, read_ms, model_ms, write_ms);
  return 0;
}

}  // namespace terramap::app
