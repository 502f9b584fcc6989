// terramap rgbd-map --sequence D --output-dir O: RGB-D odometry (Yi, Song & Cho 2014 Algorithm 3),
// the V-disparity ground plane of each frame (sec. 4.1), terrain classes by MaxWins when a terrain
// model is given, and the frames fused into a semantic voxel map (sec. 5.3).
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
//
// The pipeline is RgbdMapper (terramap/pipeline/rgbd_mapper.hpp); this file parses, reads and
// writes. Two threads: while the mapper registers frame k and fuses it into the map, a worker
// reads frame k + 1 and prepares it (RgbdMapper::prepare: odometry features, ground plane,
// terrain), none of which needs a pose.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <sstream>

#include <opencv2/core.hpp>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "progress.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/geometry/trajectory_metrics.hpp"
#include "terramap/io/color_cloud.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/frame_source.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/rgbd_sequence.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/mapping/map_render.hpp"
#include "terramap/pipeline/rgbd_mapper.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

namespace fs = std::filesystem;

/// One frame read and prepared by the worker thread.
struct ReadFrame {
  RgbdMapperPrepared prepared;
  bool end = false;  ///< no frame: the source ended
  std::string name;  ///< the frame's name (a bag: its colour image's rank in the topic)
  std::string path;  ///< its colour image
  double read_ms = 0;
};

/// "frames 0, 3 and 7" (at most 8 named, then "and N more").
std::string frameList(const std::vector<size_t>& k) {
  std::string s = k.size() == 1 ? "frame " : "frames ";
  for (size_t i = 0; i < k.size() && i < 8; ++i)
    s += (i == 0 ? "" : i + 1 == k.size() ? " and " : ", ") + std::to_string(k[i]);
  if (k.size() > 8) s += " and " + std::to_string(k.size() - 8) + " more";
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

int cameraRgbdMap(int argc, char** argv) {
  cli::Args a = rgbdMapArgs();
  if (!a.parse(argc, argv)) return 0;
  const bool from_bag = a.has("bag");
  if (from_bag == a.has("sequence")) throw cli::UsageError("give one of --sequence D and --bag BAG");
  if (!a.has("output-dir")) throw cli::UsageError("--output-dir is required");
  const std::string seq_dir = a.str(from_bag ? "bag" : "sequence"), out_dir = a.str("output-dir");
  io::BagSourceOptions bag_options = bagSourceOptions(a, from_bag, {"color-topic", "depth-topic"});
  if (out_dir.empty()) throw cli::UsageError("--output-dir is empty");
  io::RgbdSequenceOptions so;
  if (a.has("depth-scale")) {
    so.depth_scale = a.num("depth-scale");
    if (!(so.depth_scale > 0)) throw cli::UsageError("--depth-scale must be > 0, got " + a.str("depth-scale"));
  }
  const int max_frames = a.integer("max-frames");
  if (max_frames < 0) throw cli::UsageError("--max-frames must be >= 0, got " + a.str("max-frames"));
  const std::string format = a.str("map-format");
  if (format != "ply" && format != "pcd") throw cli::UsageError("--map-format must be ply or pcd, got " + format);
  RgbdMapperParams params;
  RgbdOdometryParams& op = params.odometry;
  applySettingFlags(a, RgbdOdometryParams::settings(), op);
  applySettingFlags(a, rgbdMapperSettings(), params);
  const SemanticMapParams& mp = params.map;
  try {
    params.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }

  Timer t_all;
  io::RgbdSequence seq;
  std::unique_ptr<io::FrameSource> source;
  io::BagFrameSource* bag_source = nullptr;
  std::string layout;
  if (from_bag) {
    // Frames: the colour images that have a depth image within --max-dt (others skipped, counted).
    bag_options.require_partner = true;
    bag_options.depth_scale = a.has("depth-scale") ? so.depth_scale : 1000.0;  // REP 118: 16UC1 in mm
    bag_options.max_frames = size_t(max_frames);
    auto b = std::make_unique<io::BagFrameSource>(seq_dir, bag_options);
    bag_source = b.get();
    source = std::move(b);
    seq.dir = seq_dir;
    seq.depth_scale = bag_options.depth_scale;
    if (bag_source->intrinsics()) seq.intrinsics = *bag_source->intrinsics();
    layout = "bag";
  } else {
    seq = io::openRgbdSequence(seq_dir, so);
    layout = io::toString(seq.layout);
  }
  // With a bag: at most this many (images without depth are skipped).
  const size_t n_max = from_bag ? source->size()
                       : max_frames > 0 ? std::min(seq.frames.size(), size_t(max_frames)) : seq.frames.size();
  // The image size from the first frame; the intrinsics from --intrinsics, the folder, or the default.
  // With the folder's camera.json (and no --intrinsics) its size is checked on frame 0's header,
  // before the frame is decoded.
  const bool json_k = !a.has("intrinsics") && seq.intrinsics;
  if (!from_bag) source = io::openRgbdSource(seq, json_k ? seq.intrinsics->width : 0, json_k ? seq.intrinsics->height : 0);
  io::Frame first;  // the loop's frame 0
  if (!source->next(first))
    throw FileError(seq_dir, !from_bag ? std::string("frame 0 could not be read") : "no colour image of topic " + bag_options.image_topic + " has a depth image of topic " +
                                 bag_options.depth_topic + " within --max-dt " + std::to_string(bag_options.sync.max_dt) + " s");
  PinholeIntrinsics K;
  std::string k_source = "default";
  if (a.has("intrinsics")) {
    K = io::parseIntrinsics(a.str("intrinsics"), first.image.cols, first.image.rows);
    k_source = "--intrinsics";
  } else if (seq.intrinsics) {
    K = *seq.intrinsics;
    k_source = from_bag ? "camera info topic " + bag_options.camera_info_topic : "camera.json";
  } else {
    K.width = first.image.cols;
    K.height = first.image.rows;
  }
  if (K.width != first.image.cols || K.height != first.image.rows)
    throw FileError(first.image_path, "image is " + std::to_string(first.image.cols) + "x" +
                                             std::to_string(first.image.rows) + " but the intrinsics (" + k_source +
                                             ") are for " + std::to_string(K.width) + "x" + std::to_string(K.height));
  K.validate();
  std::unique_ptr<TerrainClassifier> terrain;  // the mapper's: used by prepare(), one frame at a time
  if (a.has("terrain-model")) {
    terrain = std::make_unique<TerrainClassifier>(loadTerrainModelFile(a.str("terrain-model")));
  }
  const bool have_terrain = terrain != nullptr;

  // The truth in the folder, read before the frames: a bad file is found before the work.
  const std::vector<TrajectoryPose> truth = seq.truth.empty() ? std::vector<TrajectoryPose>() : io::readTrajectory(seq.truth);

  io::OutputSet outs;
  outs.protect(seq_dir);
  if (a.has("terrain-model")) outs.protect(a.str("terrain-model"));
  if (a.has("intrinsics") && fs::exists(a.str("intrinsics"))) outs.protect(a.str("intrinsics"));  // a camera.json
  outs.outputFolder(out_dir);
  const fs::path d(out_dir);
  const std::string map_name = "map." + format;
  const std::vector<std::string> names = {"trajectory.txt", map_name, "map.png", "frames.csv", "summary.json",
                                          "params.yaml"};
  for (const auto& nm : names) outs.stage((d / nm).string());
  auto target = [&](const std::string& nm) { return (d / nm).string(); };

  RgbdMapper mapper(K, params, std::move(terrain));
  // The worker reads frame k + 1 and prepares it (odometry features, ground plane, terrain)
  // while the mapper registers and fuses frame k.
  auto prepare = [&](size_t k) {
    ReadFrame f;
    Timer t;
    io::Frame frame;
    if (k == 0) {
      frame = std::move(first);
    } else if (!source->next(frame)) {
      if (!from_bag) throw FileError(seq_dir, "frame " + std::to_string(k) + " could not be read");
      f.end = true;  // a bag's images without depth were skipped: fewer frames than images
      return f;
    }
    f.name = frame.name;
    f.read_ms = t.lap();
    f.path = frame.image_path;
    f.prepared = blameFile(frame.image_path, [&] { return mapper.prepare(frame.image, frame.depth, frame.stamp); });
    return f;
  };

  std::vector<size_t> no_depth;  // frames without a usable depth pixel
  int ok = 0, motion = 0, keyframes = 0;
  std::vector<double> read_ms, label_ms, terrain_ms, odo_ms, prep_ms, fuse_ms;
  int planes = 0, labelled = 0, fused = 0;
  std::string csv = "frame,stamp,tracking,features,matches,ransac_inliers,icp_iterations,feature_rms_m,dense_rms_m,"
                    "keyframe,ground_plane,camera_height_m,odometry_ms,prepare_ms,read_ms,label_ms\n";
  ProgressLine progress("rgbd-map", n_max);
  Timer t_loop;
  std::future<ReadFrame> next = std::async(std::launch::async, prepare, size_t(0));
  size_t n = 0;  // frames mapped
  std::vector<std::string> frame_names;
  for (size_t k = 0; k < n_max; ++k) {
    ReadFrame f = next.get();
    throwIfInterrupted();
    if (f.end) break;
    n = k + 1;
    frame_names.push_back(f.name);
    const double read = f.read_ms;
    if (k + 1 < n_max) next = std::async(std::launch::async, prepare, k + 1);
    const std::string path = f.path;
    const std::string frame_id = from_bag ? "frame " + f.name + " (topic " + bag_options.image_topic + " message " +
                                                std::to_string(std::stoul(f.name)) + ")" : "frame " + std::to_string(k);
    const RgbdMapperFrame r = blameFile(path, [&] { return mapper.commit(std::move(f.prepared)); });
    const RgbdOdometryResult& o = r.odometry;
    if (o.status == Status::kFailed) throw FileError(path, frame_id + ": " + o.message);
    fused += r.fused;
    fuse_ms.push_back(r.fuse_ms);
    if (!r.usable_depth) no_depth.push_back(k);
    read_ms.push_back(read);
    odo_ms.push_back(o.total_ms);
    prep_ms.push_back(o.features_ms);
    if (r.labelled) {
      ++labelled;
      label_ms.push_back(r.label_ms);
      if (have_terrain) terrain_ms.push_back(r.terrain_ms);
      if (r.plane.status == Status::kOk) ++planes;
    }
    char row[512];
    std::snprintf(row, sizeof row, "%zu,%.6f,%s,%d,%d,%d,%d,%.6f,%.6f,%d,%s,%.4f,%.3f,%.3f,%.3f,%.3f\n", k,
                  r.stamp, toString(o.tracking), o.features, o.matches, o.ransac_inliers,
                  o.icp_iterations, o.feature_rms_m, o.dense_rms_m, o.keyframe ? 1 : 0,
                  !r.labelled ? "" : r.plane.status == Status::kOk ? "ok" : "none",
                  r.labelled && r.plane.status == Status::kOk ? r.plane.d : 0.0, o.total_ms, o.features_ms, read,
                  r.label_ms);
    csv += row;
    ok += o.tracking == RgbdOdometryResult::Tracking::kOk;
    motion += o.tracking == RgbdOdometryResult::Tracking::kMotionModel;
    keyframes += o.keyframe;
    progress.update(k + 1, "motion model " + std::to_string(motion));
  }
  progress.finish();
  const double loop_ms = t_loop.ms();
  // Depth that is all zero, or all beyond --map-max-depth in the unit --depth-scale gives it
  // (1e-300 units a metre: every pixel infinitely far), leaves an empty map and a pose from
  // nowhere: an error when no frame has depth, a warning naming the frames when some have none.
  if (!no_depth.empty()) {
    char why[200];
    std::snprintf(why, sizeof why, "every depth pixel is 0 or beyond --map-max-depth %g m at a depth scale of %g units a metre",
                  mp.max_depth_m, seq.depth_scale);
    const std::string example = from_bag ? "topic " + bag_options.depth_topic + " partner of image " + frame_names[no_depth[0]]
                                         : seq.frames[no_depth[0]].depth;
    if (no_depth.size() == n)
      throw FileError(seq_dir, "no usable depth in any of the " + std::to_string(n) + " frames (" + frameList(no_depth) +
                                   ", e.g. " + example + "): " + why);
    std::fprintf(stderr, "terramap rgbd-map: %s: warning: no usable depth in %zu of %zu frames (%s, e.g. %s): %s\n",
                 seq_dir.c_str(), no_depth.size(), n, frameList(no_depth).c_str(), example.c_str(), why);
  }

  const std::vector<TrajectoryPose>& poses = mapper.trajectory();
  double path = 0;
  for (size_t k = 1; k < poses.size(); ++k)
    path += (poses[k].T_world_cam.translation() - poses[k - 1].T_world_cam.translation()).norm();

  // The truth in the folder, when there is one.
  bool have_ate = false;
  AteResult ate;
  RpeResult rpe;
  std::string truth_note;
  if (!seq.truth.empty()) {
    const auto pairs = matchByStamp(poses, truth);
    if (pairs.size() >= 3) {
      ate = computeAte(poses, truth, pairs);
      rpe = computeRpe(poses, truth, pairs, 1);
      have_ate = true;
      if (!std::isfinite(ate.rmse_m) || !std::isfinite(rpe.trans_rmse_m))
        throw FileError(seq.truth, "the ATE of the estimated trajectory against it is not a finite number");
    } else {
      truth_note = std::to_string(pairs.size()) + " of the estimated poses match the truth (" + seq.truth +
                   "): no ATE (3 needed)";
    }
  }

  // Map points, class counts, picture.
  const std::vector<MapPoint> pts = mapper.map().points();
  size_t per_class[256] = {};
  for (const auto& p : pts) ++per_class[p.label];
  std::vector<io::ColorLabelPoint> cloud;
  cloud.reserve(pts.size());
  const bool true_color = a.on("true-color");
  for (const auto& p : pts) {
    io::ColorLabelPoint c;
    c.x = p.x, c.y = p.y, c.z = p.z;
    if (true_color || p.label == kMapUnknown) {
      c.r = p.r, c.g = p.g, c.b = p.b;
    } else {
      const auto bgr = mapClassColorBgr(p.label);
      c.b = bgr[0], c.g = bgr[1], c.r = bgr[2];
    }
    c.label = p.label;
    cloud.push_back(c);
  }
  std::vector<Eigen::Vector3d> path_points;
  for (const auto& p : poses) path_points.push_back(p.T_world_cam.translation());
  MapRenderParams rp;
  rp.true_color = true_color;
  const cv::Mat picture = renderMap(pts, path_points, rp);

  outs.write(target("trajectory.txt"), [&](const std::string& f) { io::writeTumTrajectory(f, poses, "estimated trajectory (terramap rgbd-map: camera to world)"); });
  outs.write(target(map_name), [&](const std::string& f) { io::writeColorLabelCloud(f, cloud); });
  outs.write(target("map.png"), [&](const std::string& f) { io::writeImage(f, picture); });
  outs.write(target("frames.csv"), [&](const std::string& f) { io::writeTextFile(f, csv); });

  const double fps = loop_ms > 0 ? 1000.0 * double(n) / loop_ms : 0;
  Json j;
  j.beginObject();
  j.kv("command", "rgbd-map").kv(from_bag ? "bag" : "sequence", seq_dir).kv("layout", layout);
  if (from_bag)
    j.kv("frames", n).kv("frames_in_sequence", bag_source->summary().connections.empty() ? 0 : n_max)
        .kv("unmatched_color", bag_source->unpaired()).kv("unmatched_depth", bag_source->unusedPartners())
        .kv("color_topic", bag_options.image_topic).kv("depth_topic", bag_options.depth_topic).kv("max_dt", bag_options.sync.max_dt);
  else
    j.kv("frames", n).kv("frames_in_sequence", seq.frames.size()).kv("unmatched_color", seq.unmatched_color);
  j.key("intrinsics").beginObject().kv("fx", K.fx).kv("fy", K.fy).kv("cx", K.cx).kv("cy", K.cy).kv("width", K.width)
      .kv("height", K.height).kv("source", k_source).endObject();
  j.kv("depth_scale", seq.depth_scale);
  j.key("tracking").beginObject().kv("ok", ok).kv("motion_model", motion).kv("keyframes", keyframes)
      .endObject();
  j.kv("path_length_m", path);
  if (have_ate) {
    j.key("truth").beginObject().kv("file", seq.truth).kv("pairs", ate.pairs).kv("ate_rmse_m", ate.rmse_m)
        .kv("ate_mean_m", ate.mean_m).kv("ate_max_m", ate.max_m).kv("rpe_trans_rmse_m", rpe.trans_rmse_m)
        .kv("rpe_rot_rmse_deg", rpe.rot_rmse_deg).endObject();
  }
  j.key("labels").beginObject().kv("terrain_model", a.has("terrain-model") ? a.str("terrain-model") : std::string())
      .kv("frames_labelled", labelled).kv("ground_plane_found", planes).endObject();
  j.key("map").beginObject().kv("file", map_name).kv("voxel_m", mp.voxel_m).kv("voxels", pts.size())
      .kv("frames_fused", fused);
  j.key("class_voxels").beginObject();
  for (uint8_t c : {uint8_t(kMapBackground), uint8_t(kMapSidewalk), uint8_t(kMapRoad), uint8_t(kMapObstacle),
                    uint8_t(kMapGround), uint8_t(kMapUnknown)})
    j.kv(mapClassName(c), per_class[c]);
  j.endObject().endObject();
  j.key("timing").beginObject().kv("loop_ms", loop_ms).kv("frames_per_s", fps)
      .kv("odometry_median_ms", median(odo_ms)).kv("odometry_prepare_median_ms", median(prep_ms))
      .kv("read_median_ms", median(read_ms))
      .kv("label_median_ms", median(label_ms)).kv("terrain_median_ms", median(terrain_ms))
      .kv("fuse_median_ms", median(fuse_ms)).kv("total_ms", t_all.ms()).endObject();
  j.endObject();
  outs.write(target("summary.json"), [&](const std::string& f) { io::writeTextFile(f, j.text()); });

  cli::ParamsYaml y;
  y.add("command", "rgbd-map");
  y.add(from_bag ? "bag" : "sequence", seq_dir);
  y.add("layout", layout);
  if (from_bag) {
    y.add("color_topic", bag_options.image_topic);
    y.add("depth_topic", bag_options.depth_topic);
    if (!bag_options.camera_info_topic.empty()) y.add("camera_info_topic", bag_options.camera_info_topic);
    y.add("max_dt", bag_options.sync.max_dt);
  }
  char kb[160];
  std::snprintf(kb, sizeof kb, "{fx: %.6g, fy: %.6g, cx: %.6g, cy: %.6g, width: %d, height: %d}", K.fx, K.fy, K.cx,
                K.cy, K.width, K.height);
  y.add("intrinsics", kb);
  y.add("depth_scale", seq.depth_scale);
  y.add("terrain_model", a.has("terrain-model") ? a.str("terrain-model") : std::string("none"));
  y.add("max_frames", max_frames);
  for (const auto& s : rgbdMapperSettings()) y.add(s, s.get(params));
  for (const auto& s : RgbdOdometryParams::settings()) y.add(s, s.get(op));
  outs.write(target("params.yaml"), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();

  std::printf("rgbd-map: %zu frames (%s layout), tracking ok %d, motion model %d, %d keyframes; path %.3f m\n",
              n, layout.c_str(), ok, motion, keyframes, path);
  if (have_ate)
    std::printf("rgbd-map: ATE RMSE %.5f m over %d poses of %s (max %.5f m); RPE %.5f m, %.4f deg per frame\n",
                ate.rmse_m, ate.pairs, seq.truth.c_str(), ate.max_m, rpe.trans_rmse_m, rpe.rot_rmse_deg);
  else if (!truth_note.empty())
    std::printf("rgbd-map: %s\n", truth_note.c_str());
  std::printf("rgbd-map: map %zu voxels of %.3g m (%zu road, %zu sidewalk, %zu background ground, %zu ground, "
              "%zu obstacle, %zu unlabelled); ground plane in %d of %d labelled frames\n",
              pts.size(), mp.voxel_m, per_class[kMapRoad], per_class[kMapSidewalk], per_class[kMapBackground],
              per_class[kMapGround], per_class[kMapObstacle], per_class[kMapUnknown], planes, labelled);
  std::printf("rgbd-map: %.1f frames/s (%.0f ms for %zu frames; medians: odometry %.1f ms (prepare %.1f ms beside "
              "the registration, on the reading thread), read %.1f ms, labels %.1f ms, fuse %.1f ms); %.0f ms in all -> %s\n",
              fps, loop_ms, n, median(odo_ms), median(prep_ms), median(read_ms), median(label_ms), median(fuse_ms),
              t_all.ms(), out_dir.c_str());
  return 0;
}

}  // namespace terramap::app
