// terramap online --sequence D --output-dir O: online learning along a traverse (Zhou et al. 2012
// sec. 7, 8.3). The frames of a sequence folder (io::openCameraSequence) go through
// terramap::OnlineLearner one by one; each frame's mask, self-evaluation and accuracy against the
// folder's truth are written, with the retraining events, the accuracy-against-frame plot of the
// online and the fixed classifier (the paper's Fig. 15), the mIoU-against-frame plot (with the
// horizon line and the best-row oracle), summary.json and params.yaml. The truth is the folder's
// gt_2/ (ForestClass ids) or, with --truth DIR, hand-drawn binary masks of some of the frames.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "camera_module.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "progress.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/error_context.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/camera_sequence.hpp"
#include "terramap/io/ros_messages.hpp"
#include "terramap/io/ros_tf.hpp"
#include "terramap/io/frame_source.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/pipeline/online.hpp"
#include "terramap/pipeline/online_settings.hpp"
#include "terramap/vision/line_plot.hpp"
#include "terramap/vision/visual_features.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

namespace fs = std::filesystem;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string sizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

/// A frame's truth as metric codes (1 ground, 0 non-ground, 2 left out; learning/metrics.hpp), in
/// two views. `accuracy` leaves out what the pixel accuracy always left out (gt_2: class 0 only,
/// so sky counts as non-ground and the figures stay comparable with earlier runs); `iou` what the
/// IoUs leave out (gt_2: 0 unknown and 7 sky). gt_2 ids: drivable = 1 soil, 2 grass; every other
/// id (trunk, canopy, bush, log, rock, tall grass, ...) is non-ground. Hand-drawn masks (> 127
/// ground) leave nothing out: both views are the same.
struct FrameTruth {
  cv::Mat accuracy, iou;  ///< CV_8UC1 codes
};

FrameTruth forestTruth(const cv::Mat& ids) {
  FrameTruth t{cv::Mat(ids.size(), CV_8UC1), cv::Mat(ids.size(), CV_8UC1)};
  for (int y = 0; y < ids.rows; ++y) {
    const uint8_t* c = ids.ptr<uint8_t>(y);
    uint8_t* a = t.accuracy.ptr<uint8_t>(y);
    uint8_t* u = t.iou.ptr<uint8_t>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const uint8_t ground = (c[x] == 1 || c[x] == 2) ? 1 : 0;
      a[x] = c[x] == 0 ? 2 : ground;
      u[x] = (c[x] == 0 || c[x] == 7) ? 2 : ground;
    }
  }
  return t;
}

FrameTruth maskTruth(const cv::Mat& mask) {
  cv::Mat t = (mask > 127) / 255;  // 0 / 1
  return {t, t};
}

ByteImage view(const cv::Mat& m) { return {m.data, m.cols, m.rows, m.step[0]}; }

/// Of the truth's non-ground pixels (gt_2: every id but 0 unknown, 1 soil, 2 grass, 7 sky) below
/// the horizon line (where `below` is non-zero), the share `mask` calls non-ground: what accuracy
/// alone hides when a classifier calls too much ground (above the line the morphology alone
/// removes them). `truth` holds FrameTruth::iou codes. NaN when there are none.
double obstacleRecall(const cv::Mat& mask, const cv::Mat& truth, const cv::Mat& below) {
  size_t n = 0, right = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const uint8_t* t = truth.ptr<uint8_t>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const uint8_t* b = below.ptr<uint8_t>(y);
    for (int x = 0; x < truth.cols; ++x)
      if (t[x] == 0 && b[x]) {
        ++n;
        right += m[x] <= 127 ? 1 : 0;
      }
  }
  return n ? double(right) / double(n) : kNaN;
}

/// Share of all pixels `mask` calls ground (> 127). NaN for an empty mask.
double groundShare(const cv::Mat& mask) {
  return mask.empty() ? kNaN : double(cv::countNonZero(mask > 127)) / double(mask.total());
}

/// The --truth DIR mask of each frame ("" for a frame without one): DIR/ground_truth_NAME.png or
/// DIR/NAME.png. FileError naming DIR when it is not a folder or no mask matches a frame, naming
/// the mask when a frame has two.
std::vector<std::string> truthMasks(const std::string& dir, const std::vector<std::string>& names, const std::string& where) {
  const std::string kind = io::pathKind(dir);
  if (kind.empty()) throw FileError(dir, "no such folder (--truth: a folder of masks ground_truth_NAME.png or NAME.png)");
  if (kind != "a folder") throw FileError(dir, "is " + kind + ", not a folder (--truth: a folder of masks)");
  const std::vector<std::string> files = io::listFiles(dir, {".png"});
  const std::set<std::string> have(files.begin(), files.end());
  std::vector<std::string> out(names.size());
  size_t found = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    const std::string long_name = "ground_truth_" + n + ".png", short_name = n + ".png";
    const bool l = have.count(long_name) > 0, s = have.count(short_name) > 0;
    if (l && s)
      throw FileError((fs::path(dir) / short_name).string(),
                      "frame " + n + " has two truth masks: " + long_name + " and " + short_name + "; keep one");
    if (!l && !s) continue;
    out[i] = (fs::path(dir) / (l ? long_name : short_name)).string();
    ++found;
  }
  if (found == 0)
    throw FileError(dir, "no truth mask matches a frame of " + where + " (expected ground_truth_NAME.png or "
                         "NAME.png, NAME a frame's name, e.g. ground_truth_" + names.front() + ".png)");
  return out;
}

/// The LIDAR-to-image calibration a bag records: its camera info topic's first CameraInfo and the
/// camera-from-LIDAR pose composed from the transforms of `tf_topic`, between the frame of the
/// first scan and that of the camera info. FileError naming the bag when the two frames are not
/// connected or the camera info is for another image size.
CameraModel bagCamera(const std::string& path, const io::BagSourceOptions& o, const std::string& tf_topic, const io::ImageSize& size) {
  std::unique_ptr<io::Bag> bag = io::openBag(path);
  const std::vector<io::RosTransform> tfs = io::readBagTransforms(*bag, tf_topic, "--tf-topic");
  io::PointCloud2Info scan;
  io::readBagScan(*bag, o.scan_topic, 0, &scan, "--scan-topic");
  io::requireTopic(*bag, o.camera_info_topic, {"sensor_msgs/CameraInfo"}, "--camera-info-topic");
  bag->select({o.camera_info_topic});
  io::BagMessage m;
  bag->next(m);
  const io::CameraInfoMessage info = blameFile(path, [&] {
    return withContext(path, "topic " + o.camera_info_topic + " message 0: ",
                       [&] { return io::decodeCameraInfo(m.data.data(), m.data.size(), m.encoding); });
  });
  const std::optional<Eigen::Isometry3d> T = io::lookupTransform(tfs, info.frame_id, scan.frame_id);
  if (!T) {
    std::set<std::string> frames;
    for (const io::RosTransform& t : tfs) frames.insert(t.parent), frames.insert(t.child);
    std::string have;
    for (const std::string& f : frames) have += " " + f;
    throw FileError(path, "no transform from the scan's frame '" + scan.frame_id + "' to the camera's frame '" + info.frame_id +
                              "' in " + tf_topic + " (its frames:" + (have.empty() ? std::string(" none") : have) +
                              "); give --calib C instead");
  }
  if (int(info.width) != size.width || int(info.height) != size.height)
    throw FileError(path, "topic " + o.camera_info_topic + ": the camera info is for " + std::to_string(info.width) + "x" +
                              std::to_string(info.height) + " images, topic " + o.image_topic + " has " + io::sizeText(size) + " ones");
  return blameFile(path, [&] { return io::cameraFromCameraInfo(info, *T); });
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  size_t n = 0;
  for (double x : v)
    if (!std::isnan(x)) s += x, ++n;
  return n ? s / double(n) : kNaN;
}

std::string cell(double v, const char* fmt = "%.6f") {
  if (std::isnan(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string fixedText(double v, const char* fmt) {
  if (std::isnan(v)) return "n/a";
  char b[40];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

}  // namespace

int cameraOnline(int argc, char** argv) {
  cli::Args a = onlineArgs();
  if (!a.parse(argc, argv)) return 0;
  const bool from_bag = a.has("bag");
  if (from_bag == a.has("sequence")) throw cli::UsageError("give one of --sequence D and --bag BAG");
  if (!a.has("output-dir")) throw cli::UsageError("--output-dir is required");
  const std::string seq_dir = a.str(from_bag ? "bag" : "sequence"), out_dir = a.str("output-dir");
  if (seq_dir.empty()) throw cli::UsageError(std::string("--") + (from_bag ? "bag" : "sequence") + " is empty");
  const io::BagSourceOptions bag_options = bagSourceOptions(a, from_bag, {"image-topic", "scan-topic"});
  if (from_bag && a.has("calib") == a.has("camera-info-topic"))
    throw cli::UsageError("--bag needs one of --calib C (the LIDAR-to-camera calibration: terramap YAML or KITTI calib.txt) "
                          "and --camera-info-topic T (the camera's intrinsics, with its pose to the LIDAR from --tf-topic)");
  if (!from_bag && a.has("calib")) throw cli::UsageError("--calib is for --bag (a sequence folder holds its calibration)");
  if (a.has("tf-topic") && !a.has("camera-info-topic")) throw cli::UsageError("--tf-topic is for --bag with --camera-info-topic");
  if (out_dir.empty()) throw cli::UsageError("--output-dir is empty");
  const long max_frames = a.integer("max-frames");
  if (max_frames < 0) throw cli::UsageError("--max-frames must be >= 0, got " + a.str("max-frames"));
  const bool fixed = a.has("fixed");

  const std::string config = a.str("config");
  if (config != "terramap" && config != "paper")
    throw cli::UsageError("--config must be terramap or paper, got '" + config + "'");
  // A flag's default is terramap's: with --config paper only a flag given explicitly overrides it.
  OnlineParams p = config == "paper" ? OnlineParams::paper() : OnlineParams{};
  p.compare_fixed = !fixed;  // the fixed classifier measured on the same frames (--fixed: onlineSettings' fixed)
  applySettingFlags(a, onlineSettings(), p);
  // selfsup's flags (select, texture, max-train, horizon-margin): given ones override.
  applySettingFlags(a, selfSupSettings(), p.selfsup);
  if (!a.has("capacity")) p.database.capacity = p.selfsup.visual.max_train_samples;
  p.database.max_new = std::min(p.database.max_new, p.database.capacity);
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  const std::string model_path = resolveModelPath(a.str("model"));

  // The sequence's index first: a missing image, scan or calibration is found before anything is
  // written.
  io::CameraSequenceOptions so;
  so.lidar_every = fixed ? 0 : p.lidar_every;
  so.max_frames = size_t(max_frames);
  io::CameraSequence seq;
  std::unique_ptr<io::BagFrameSource> bag_source;
  std::vector<std::string> names;  // the frames' names, for the truth masks
  if (from_bag) {
    io::BagSourceOptions bo = bag_options;
    bo.max_frames = size_t(max_frames);
    bag_source = std::make_unique<io::BagFrameSource>(seq_dir, bo);
    for (size_t i = 0; i < bag_source->size(); ++i) names.push_back(bagFrameName(i));
    seq.dir = seq_dir;
    seq.total_frames = bag_source->summary().connections.empty() ? 0 : bag_source->size();
    seq.calib_path = a.has("calib") ? a.str("calib") : "camera info " + bag_options.camera_info_topic + " + " + a.str("tf-topic");
  } else {
    seq = io::openCameraSequence(seq_dir, so);
    for (const io::CameraSequenceFrame& f : seq.frames) names.push_back(f.name);
  }
  const size_t n_frames = names.size();
  // The truth: gt_2/ of the folder, or with --truth the hand-drawn masks (gt_2/ then unused).
  const bool mask_truth = a.has("truth");
  const std::string truth_dir = mask_truth ? a.str("truth") : std::string();
  if (mask_truth && truth_dir.empty()) throw cli::UsageError("--truth is empty");
  std::vector<std::string> truth_paths;
  if (mask_truth) {
    truth_paths = truthMasks(truth_dir, names, seq_dir);
  } else {
    truth_paths.assign(n_frames, "");
    for (size_t i = 0; i < seq.frames.size(); ++i) truth_paths[i] = seq.frames[i].truth;
  }
  const size_t truth_frames = size_t(std::count_if(truth_paths.begin(), truth_paths.end(),
                                                   [](const std::string& t) { return !t.empty(); }));
  const bool have_truth = truth_frames > 0;

  io::OutputSet outs;
  outs.protect(seq_dir);
  outs.protect(model_path);
  if (mask_truth) outs.protect(truth_dir);
  if (from_bag && a.has("calib")) outs.protect(a.str("calib"));
  outs.outputFolder(out_dir);
  const fs::path d(out_dir);
  auto target = [&](const char* n) { return (d / n).string(); };
  for (const char* n : {"frames.csv", "events.csv", "accuracy.png", "summary.json", "params.yaml"}) outs.stage(target(n));
  if (have_truth) outs.stage(target("iou.png"));
  outs.stage(target("drift.png"));
  const fs::path masks_tmp = outs.stageFolder(target("masks"));

  Timer t_all;
  const GroundModel gm = loadGroundModel(model_path);
  // The frames: sizes from the images' headers before any is decoded, frame 0's calibration
  // checked against its size (with calib/NNNNNN.txt every frame's), here, before the first step.
  const std::unique_ptr<io::FrameSource> source = from_bag ? std::move(bag_source) : io::openCameraSequenceSource(seq);
  const io::ImageSize size0 = *source->imageSize();
  const CameraModel camera = !from_bag        ? *source->calibration()
                             : a.has("calib") ? loadCamera(a.str("calib"), size0, seq_dir)
                                              : bagCamera(seq_dir, bag_options, a.str("tf-topic"), size0);
  const bool per_frame_calibration = seq.calibration == io::SequenceCalibration::kKittiFrames;
  // Hand-drawn masks: every one's size from its header before the first step.
  if (mask_truth)
    for (size_t i = 0; i < n_frames; ++i) {
      if (truth_paths[i].empty()) continue;
      const std::string& name = names[i];
      const io::ImageSize st = withContext(truth_paths[i], "frame " + name + ": ", [&] { return io::readImageSize(truth_paths[i]); });
      if (st.width != size0.width || st.height != size0.height)
        throw FileError(truth_paths[i], "frame " + name + ": truth mask is " + io::sizeText(st) + ", the images " +
                                            io::sizeText(size0));
    }
  OnlineLearner learner(gm, camera, p);  // params validated above; the camera by readFrameCalibration

  std::string csv = "frame,eafp,eafn,eaf,t_afp,t_afn,t_af,retrained,trigger,training_size,support_vectors,accuracy,"
                    "fixed_accuracy,obstacle_recall,fixed_obstacle_recall,horizon_accuracy,ms,ground_iou,non_ground_iou,"
                    "miou,fixed_ground_iou,fixed_non_ground_iou,fixed_miou,horizon_miou,oracle_miou,oracle_row,"
                    "ground_share,fixed_ground_share,truth_ground_share,rejected,lidar_agreement,lidar_pixels\n";
  std::string events = "frame,trigger,candidates,added,removed,size,retrain_ms,kept\n";
  std::vector<double> xs, acc, facc, obs, fobs, hz, eafs, step_ms, all_ms, retrain_ms, fixed_ms;
  // The IoUs (ground, non-ground, mean) of online, fixed, the horizon line and the best-row oracle,
  // the oracle's row and the ground shares of the masks and the truth, a frame (NaN: not scored).
  std::vector<double> giou, ngiou, miou, fgiou, fngiou, fmiou, hmiou, omiou, orow, gshare, fgshare, tgshare;
  std::vector<double> vision_events, lidar_events;  // frames of the retrainings (the plot's markers)
  std::vector<double> undone_events, agreement;      // retrainings the guard undid; lidar_agreement a frame
  std::optional<OnlineStepResult> first_result;
  std::vector<double> t_afs;  // the EAF threshold in force, a frame
  size_t lidar_trainings = 0, events_n = 0;
  cv::Mat line_mask;  // the horizon-line baseline (with truth)
  bool line_stale = true;  // a LIDAR training since line_mask was drawn
  ProgressLine progress("online", n_frames);
  for (size_t i = 0; i < n_frames; ++i) {
    throwIfInterrupted();
    io::Frame f;
    io::FrameParts parts;
    parts.scan = learner.wantsScan();
    if (!source->next(f, parts)) throw FileError(seq_dir, "frame " + std::to_string(i) + " could not be read");
    if (i == 0 && !f.scan && from_bag)
      throw FileError(seq_dir, "frame " + f.name + " (topic " + bag_options.image_topic + " message 0): no scan of topic " +
                                   bag_options.scan_topic + " within --max-dt " + fixedText(bag_options.sync.max_dt, "%g") +
                                   " s of its header stamp: the first frame trains from the LIDAR");
    if (from_bag && f.scan) ++seq.scans;
    const cv::Mat& img = f.image;
    const std::optional<Scan>& scan = f.scan;
    // KITTI object folders: a calibration a frame (frame 0's is the learner's).
    const CameraModel* frame_camera = scan && i > 0 && per_frame_calibration ? &*f.calibration : nullptr;
    OnlineStepResult r = withContext(f.scan_path.empty() ? f.image_path : f.scan_path, "frame " + f.name + ": ", [&] {
      return learner.step(img, scan ? &*scan : nullptr, frame_camera);
    });
    if (r.lidar_trained) line_stale = true;
    if (r.status == Status::kOk && !r.message.empty()) progress.note("frame " + f.name + ": " + r.message);
    if (r.status != Status::kOk)
      throw FileError(f.scan_path.empty() ? f.image_path : f.scan_path, "frame " + f.name + ": " +
                                                             (r.message.empty() ? "the online step failed" : r.message));

    double accuracy = kNaN, fixed_accuracy = kNaN, obstacles = kNaN, fixed_obstacles = kNaN, horizon_accuracy = kNaN;
    BinaryMetrics on_m, fx_m, hz_m;  // against the IoU truth; total() 0: not scored
    BestRowResult oracle;
    double truth_share = kNaN;
    const std::string& truth_path = truth_paths[i];
    if (!truth_path.empty()) {
      const io::ImageSize st = withContext(truth_path, "frame " + f.name + ": ", [&] { return io::readImageSize(truth_path); });
      if (st.width != img.cols || st.height != img.rows)
        throw FileError(truth_path, "frame " + f.name + ": truth is " + io::sizeText(st) + ", the image " + sizeText(img));
      const cv::Mat raw = withContext(truth_path, "frame " + f.name + ": ", [&] { return io::readGrayImage(truth_path); });
      if (raw.size() != img.size())
        throw FileError(truth_path, "frame " + f.name + ": truth is " + sizeText(raw) + ", the image " + sizeText(img));
      const FrameTruth truth = mask_truth ? maskTruth(raw) : forestTruth(raw);
      // The baseline a classifier must beat: every pixel ground, through the same morphology
      // (so everything below the horizon line of the last LIDAR training, which a reselecting
      // refresh fits again): drawn again after each LIDAR training.
      if (line_stale) {
        selfEvaluate(cv::Mat(img.size(), CV_32F, cv::Scalar(1.f)), learner.evalParams(), line_mask);
        line_stale = false;
      }
      auto accuracyOf = [&](const cv::Mat& mask) {
        const BinaryMetrics m = maskMetrics(view(mask), view(truth.accuracy));
        return m.total() ? m.accuracy() : kNaN;
      };
      accuracy = accuracyOf(r.mask);
      obstacles = obstacleRecall(r.mask, truth.iou, line_mask);
      on_m = maskMetrics(view(r.mask), view(truth.iou));
      if (fixed) {
        fixed_accuracy = accuracy;
        fixed_obstacles = obstacles;
        fx_m = on_m;
      } else if (!r.fixed_mask.empty()) {
        fixed_accuracy = accuracyOf(r.fixed_mask);
        fixed_obstacles = obstacleRecall(r.fixed_mask, truth.iou, line_mask);
        fx_m = maskMetrics(view(r.fixed_mask), view(truth.iou));
      }
      horizon_accuracy = accuracyOf(line_mask);
      hz_m = maskMetrics(view(line_mask), view(truth.iou));
      oracle = bestRowOracle(view(truth.iou));
      truth_share = double(cv::countNonZero(truth.iou == 1)) / double(truth.iou.total());
    }
    auto scored = [](const BinaryMetrics& m, double (BinaryMetrics::*f)() const) {
      return m.total() ? (m.*f)() : kNaN;
    };
    giou.push_back(scored(on_m, &BinaryMetrics::iou));
    ngiou.push_back(scored(on_m, &BinaryMetrics::nonGroundIou));
    miou.push_back(scored(on_m, &BinaryMetrics::miou));
    fgiou.push_back(scored(fx_m, &BinaryMetrics::iou));
    fngiou.push_back(scored(fx_m, &BinaryMetrics::nonGroundIou));
    fmiou.push_back(scored(fx_m, &BinaryMetrics::miou));
    hmiou.push_back(scored(hz_m, &BinaryMetrics::miou));
    omiou.push_back(oracle.row >= 0 ? oracle.metrics.miou() : kNaN);
    orow.push_back(oracle.row >= 0 ? double(oracle.row) : kNaN);
    gshare.push_back(groundShare(r.mask));
    fgshare.push_back(fixed ? gshare.back() : groundShare(r.fixed_mask));
    tgshare.push_back(truth_share);
    io::writeImage((masks_tmp / (f.name + ".png")).string(), r.mask);

    const bool trained_here = i > 0 && (r.retrained || r.lidar_trained);
    if (r.lidar_trained) ++lidar_trainings;
    if (trained_here) (r.lidar_trained ? lidar_events : vision_events).push_back(double(i));
    if (r.rejected) undone_events.push_back(double(i));
    agreement.push_back(r.lidar_agreement < 0 ? kNaN : r.lidar_agreement);
    char row[512];
    std::snprintf(row, sizeof row, "%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%s,%zu,%zu,%s,%s,%s,%s,%s,%.2f", i, r.eval.eafp,
                  r.eval.eafn, r.eval.eaf, r.t_afp, r.t_afn, r.t_af, trained_here ? 1 : 0, r.trigger.c_str(),
                  r.training_size, r.support_vectors, cell(accuracy).c_str(), cell(fixed_accuracy).c_str(),
                  cell(obstacles).c_str(), cell(fixed_obstacles).c_str(), cell(horizon_accuracy).c_str(), r.total_ms);
    csv += row;  // the IoU columns follow
    for (const std::vector<double>* v : {&giou, &ngiou, &miou, &fgiou, &fngiou, &fmiou, &hmiou, &omiou})
      csv += "," + cell(v->back());
    csv += "," + cell(orow.back(), "%.0f");
    for (const std::vector<double>* v : {&gshare, &fgshare, &tgshare}) csv += "," + cell(v->back());
    std::snprintf(row, sizeof row, ",%d,%s,%zu\n", r.rejected ? 1 : 0,
                  cell(r.lidar_agreement < 0 ? kNaN : r.lidar_agreement).c_str(), r.lidar_pixels);
    csv += row;
    if (trained_here || r.rejected) {
      std::snprintf(row, sizeof row, "%zu,%s,%zu,%zu,%zu,%zu,%.2f,%d\n", i, r.trigger.c_str(), r.update.candidates,
                    r.update.added, r.update.removed, r.update.size, r.retrain_ms, r.rejected ? 0 : 1);
      events += row;
      ++events_n;
      retrain_ms.push_back(r.retrain_ms);
    }
    if (i > 0) {
      all_ms.push_back(r.total_ms);
      if (!trained_here && !r.rejected) step_ms.push_back(r.total_ms - r.fixed_ms);
      if (!fixed) fixed_ms.push_back(r.fixed_ms);
    }
    xs.push_back(double(i));
    acc.push_back(accuracy);
    facc.push_back(fixed_accuracy);
    obs.push_back(obstacles);
    fobs.push_back(fixed_obstacles);
    hz.push_back(horizon_accuracy);
    eafs.push_back(r.eval.eaf);
    t_afs.push_back(r.t_af);
    if (i == 0) {
      first_result = r;
      first_result->mask.release();
      first_result->mask_raw.release();
      first_result->decision.release();
      first_result->fixed_mask.release();
    }

    char extra[160];
    if (have_truth && fixed)
      std::snprintf(extra, sizeof extra, "acc %s", fixedText(mean(acc), "%.3f").c_str());
    else if (have_truth)
      std::snprintf(extra, sizeof extra, "retrained %zu, acc %s (fixed %s)", learner.retrainings(),
                    fixedText(mean(acc), "%.3f").c_str(), fixedText(mean(facc), "%.3f").c_str());
    else
      std::snprintf(extra, sizeof extra, "retrained %zu, EAF %.3f", learner.retrainings(), r.eval.eaf);
    progress.update(i + 1, extra);
  }
  progress.finish();

  // The plot: accuracy against frame (Fig. 15), or EAF when the folder has no truth.
  std::vector<PlotSeries> series;
  LinePlotParams lp;
  lp.xlabel = "frame";
  lp.integer_x = true;
  if (have_truth) {
    if (!fixed) series.push_back({"online", xs, acc, {}});
    series.push_back({fixed ? "fixed (--fixed)" : "fixed (frame 0)", xs, facc, {}});
    series.push_back({"horizon line (all ground below it)", xs, hz, {}});
    lp.ylabel = mask_truth ? "pixel accuracy (hand-drawn masks)" : "pixel accuracy (drivable = soil, grass)";
    lp.title = "Accuracy against frame: online and fixed classifier (Zhou et al. 2012 Fig. 15)";
  } else {
    series.push_back({fixed ? "EAF (fixed)" : "EAF (online)", xs, eafs, {}});
    series.push_back({"T_AF (retraining threshold)", xs, t_afs, {}});
    lp.ylabel = "EAF (eq. 19)";
    lp.title = "EAF against frame (no gt_2 truth in the sequence: accuracy not measured)";
  }
  const cv::Mat plot = drawLinePlot(series, lp);
  // mIoU against frame: online, fixed, the horizon line, the best-row oracle (the baseline to
  // beat), with the frames of the retrainings as markers in a row under the curves.
  cv::Mat iou_plot;
  if (have_truth) {
    std::vector<PlotSeries> is;
    if (!fixed) is.push_back({"online", xs, miou, {}});
    is.push_back({fixed ? "fixed (--fixed)" : "fixed (frame 0)", xs, fmiou, {}});
    is.push_back({"horizon line (all ground below it)", xs, hmiou, {}});
    is.push_back({"best-row oracle (chosen with the truth)", xs, omiou, {}});
    double lo = std::numeric_limits<double>::infinity();
    for (const PlotSeries& ps : is)
      for (double v : ps.y)
        if (!std::isnan(v)) lo = std::min(lo, v);
    const double mark_y = std::isfinite(lo) ? lo - 0.02 : 0.0;
    if (!vision_events.empty())
      is.push_back({"retraining (self-evaluation)", vision_events, std::vector<double>(vision_events.size(), mark_y), {}, false});
    if (!lidar_events.empty())
      is.push_back({"LIDAR refresh", lidar_events, std::vector<double>(lidar_events.size(), mark_y - 0.015), {}, false});
    LinePlotParams ip = lp;
    ip.ylabel = mask_truth ? "mIoU (ground, non-ground; hand-drawn masks)" : "mIoU (ground, non-ground; sky, unknown left out)";
    ip.title = "mIoU against frame: online, fixed, horizon line, best-row oracle";
    iou_plot = drawLinePlot(is, ip);
  }

  // Drift (issue 21, part 3): the share of the picture each mask calls ground, the truth's, and the
  // classifier's own agreement with the scan's training pixels (what triggers a refresh when it
  // drops), with the retrainings, the refreshes and the retrainings the guard undid.
  cv::Mat drift_plot;
  {
    std::vector<PlotSeries> ds;
    if (!fixed) ds.push_back({"ground share, online mask", xs, gshare, {}});
    ds.push_back({fixed ? "ground share, fixed (--fixed)" : "ground share, fixed (frame 0)", xs, fgshare, {}});
    if (have_truth) ds.push_back({"ground share, truth", xs, tgshare, {}});
    ds.push_back({"classifier's agreement with the scan's labels", xs, agreement, {}});
    if (!vision_events.empty())
      ds.push_back({"retraining kept", vision_events, std::vector<double>(vision_events.size(), 0.03), {}, false});
    if (!undone_events.empty())
      ds.push_back({"retraining undone (guard)", undone_events, std::vector<double>(undone_events.size(), 0.06), {}, false});
    if (!lidar_events.empty())
      ds.push_back({"LIDAR refresh", lidar_events, std::vector<double>(lidar_events.size(), 0.0), {}, false});
    LinePlotParams dp = lp;
    dp.ylabel = "share of the picture / of the scan's training pixels";
    dp.title = "Drift: ground called, and the classifier judged by the scan, against frame";
    drift_plot = drawLinePlot(ds, dp);
  }

  const double acc_mean = mean(acc), facc_mean = mean(facc);
  const double step_med = median(step_ms), retrain_med = median(retrain_ms);
  outs.write(target("frames.csv"), [&](const std::string& f) { io::writeTextFile(f, csv); });
  outs.write(target("events.csv"), [&](const std::string& f) { io::writeTextFile(f, events); });
  outs.write(target("accuracy.png"), [&](const std::string& f) { io::writeImage(f, plot); });
  if (have_truth) outs.write(target("iou.png"), [&](const std::string& f) { io::writeImage(f, iou_plot); });
  outs.write(target("drift.png"), [&](const std::string& f) { io::writeImage(f, drift_plot); });

  const OnlineStepResult& r0 = *first_result;
  Json j;
  j.beginObject();
  j.kv("command", "online").kv(from_bag ? "bag" : "sequence", seq_dir).kv("ground_model", model_path)
      .kv("calibration", from_bag ? "file " + seq.calib_path : std::string(io::toString(seq.calibration)) + " " + seq.calib_path);
  if (from_bag) j.kv("image_topic", bag_options.image_topic).kv("scan_topic", bag_options.scan_topic).kv("max_dt", bag_options.sync.max_dt);
  j.kv("frames", n_frames).kv("frames_in_sequence", seq.total_frames).kv("scans", seq.scans)
      .kv("truth_frames", truth_frames).kv("truth", mask_truth ? "masks " + truth_dir : std::string("gt_2"));
  j.key("image_size").beginArray().value(size0.width).value(size0.height).endArray();
  j.kv("fixed", fixed).kv("config", config).kv("retrainings", learner.retrainings())
      .kv("retrainings_undone", learner.rejections()).kv("lidar_trainings", lidar_trainings)
      .kv("events", events_n);
  // Table III of the paper: the whole traverse, frames 1-40 and 41 on (1-based, as the paper).
  auto part = [](const std::vector<double>& v, size_t a, size_t b) {
    return mean(std::vector<double>(v.begin() + long(std::min(a, v.size())), v.begin() + long(std::min(b, v.size()))));
  };
  j.key("accuracy").beginObject().kv("online", fixed ? kNaN : acc_mean).kv("fixed", facc_mean)
      .kv("online_frames_1_40", fixed ? kNaN : part(acc, 0, 40)).kv("fixed_frames_1_40", part(facc, 0, 40))
      .kv("online_frames_41_on", fixed ? kNaN : part(acc, 40, acc.size()))
      .kv("fixed_frames_41_on", part(facc, 40, facc.size()))
      .kv("horizon_line", mean(hz))
      .kv("obstacle_recall_online", fixed ? kNaN : mean(obs)).kv("obstacle_recall_fixed", mean(fobs))
      .kv("measured", have_truth).endObject();
  // The IoUs, the oracle and the ground shares: the means over the scored frames of the whole
  // traverse, frames 1-40 and 41 on.
  auto split = [&](const char* k, const std::vector<double>& v) {
    j.key(k).beginObject().kv("all", mean(v)).kv("frames_1_40", part(v, 0, 40))
        .kv("frames_41_on", part(v, 40, v.size())).endObject();
  };
  const std::vector<double> none(n_frames, kNaN);  // --fixed: no online classifier
  j.key("iou").beginObject();
  j.key("miou").beginObject();
  split("online", fixed ? none : miou);
  split("fixed", fmiou);
  split("horizon_line", hmiou);
  split("oracle", omiou);
  j.endObject();
  j.key("ground_iou").beginObject();
  split("online", fixed ? none : giou);
  split("fixed", fgiou);
  j.endObject();
  j.key("non_ground_iou").beginObject();
  split("online", fixed ? none : ngiou);
  split("fixed", fngiou);
  j.endObject();
  split("oracle_row", orow);
  j.key("ground_share").beginObject();
  split("online", fixed ? none : gshare);
  split("fixed", fgshare);
  split("truth", tgshare);
  j.endObject();
  j.kv("measured", have_truth).endObject();
  j.key("first_frame").beginObject();
  if (r0.selfsup) {
    const SelfSupResult& s = *r0.selfsup;
    j.kv("training_ground", s.training.ground).kv("training_non_ground", s.training.non_ground);
    j.key("selected").beginArray();
    for (int fi : s.model.selected) j.value(visualFeatureNames()[size_t(fi)]);
    j.endArray();
    j.kv("C", s.visual.C).kv("gamma", s.visual.gamma).kv("cv_accuracy", s.visual.cv_accuracy)
        .kv("support_vectors", s.visual.support_vectors).kv("selfsup_ms", s.total_ms);
  }
  j.kv("eafp", r0.eval.eafp).kv("eafn", r0.eval.eafn).kv("eaf", r0.eval.eaf).kv("t_afp", r0.t_afp)
      .kv("t_afn", r0.t_afn).kv("t_af", r0.t_af).kv("training_size", r0.training_size)
      .kv("accuracy", acc.empty() ? kNaN : acc[0]).kv("ms", r0.total_ms).endObject();
  j.key("timings_ms").beginObject().kv("step_median", step_med).kv("step_all_median", median(all_ms))
      .kv("retrain_median", retrain_med).kv("fixed_compare_median", median(fixed_ms))
      .kv("first_frame", r0.total_ms).kv("total", t_all.ms()).endObject();
  j.endObject();
  outs.write(target("summary.json"), [&](const std::string& f) { io::writeTextFile(f, j.text()); });

  cli::ParamsYaml y;
  y.add("command", "online");
  y.add(from_bag ? "bag" : "sequence", seq_dir);
  if (from_bag) {
    y.add("image_topic", bag_options.image_topic);
    y.add("scan_topic", bag_options.scan_topic);
    y.add("max_dt", bag_options.sync.max_dt);
    y.add("calibration", seq.calib_path);
  } else {
    y.add("calibration", std::string(io::toString(seq.calibration)));
  }
  y.add("ground_model", model_path);
  y.add("max_frames", double(max_frames));
  y.add("config", config);
  for (const auto& s : onlineSettings()) y.add(s, s.get(p));
  for (const std::string& k : onlineSelfSupKeys()) {
    const auto* s = findSetting(selfSupSettings(), k);
    y.add(*s, s->get(p.selfsup));
  }
  // The parts' settings online sets itself (max_new from the capacity) or leaves at their defaults.
  const auto add_part = [&y](const auto& table, const char* key, const auto& of) {
    const auto* s = findSetting(table, key);
    y.add(*s, s->get(of));
  };
  add_part(trainingDatabaseSettings(), "max_new", p.database);
  add_part(selfEvalSettings(), "candidate_step", p.eval);
  // The first frame's whole chain, each part's table, with the values it used (scaled to the image).
  cli::ParamsYaml chain;
  describeSelfSupParams(r0.selfsup ? r0.selfsup->used : p.selfsup, chain);
  if (r0.selfsup) {
    chain.add("C", r0.selfsup->visual.C);
    chain.add("gamma", r0.selfsup->visual.gamma);
  }
  y.addSection("selfsup", chain);
  y.add("truth", mask_truth ? truth_dir : std::string("gt_2"));
  if (mask_truth) {
    y.addYaml("accuracy_classes", "{ground: mask > 127}");
    y.addYaml("iou_classes", "{ground: mask > 127}");
  } else {
    y.addYaml("accuracy_classes", "{drivable: [1, 2], left_out: [0]}");
    y.addYaml("iou_classes", "{drivable: [1, 2], left_out: [0, 7], non_ground: every other id}");
  }
  outs.write(target("params.yaml"), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();

  const std::string accuracy_text =
      !have_truth ? std::string("accuracy not measured (no gt_2)")
                  : "accuracy online " + (fixed ? std::string("n/a") : fixedText(acc_mean, "%.4f")) + " fixed " +
                        fixedText(facc_mean, "%.4f") + " (horizon line " + fixedText(mean(hz), "%.4f") +
                        "), obstacle recall online " + (fixed ? std::string("n/a") : fixedText(mean(obs), "%.4f")) +
                        " fixed " + fixedText(mean(fobs), "%.4f") + ", mIoU online " +
                        (fixed ? std::string("n/a") : fixedText(mean(miou), "%.4f")) + " fixed " +
                        fixedText(mean(fmiou), "%.4f") + " (horizon line " + fixedText(mean(hmiou), "%.4f") +
                        ", best-row oracle " + fixedText(mean(omiou), "%.4f") + ")";
  const std::string refreshes =
      lidar_trainings > 1 ? " (+" + std::to_string(lidar_trainings - 1) + " from the LIDAR)" : std::string();
  const std::string undone =
      learner.rejections() ? ", " + std::to_string(learner.rejections()) + " undone by the guard" : std::string();
  std::printf("online: %zu frames %s, %zu retrainings%s%s, %s; step median %s, retrain median %s\n", n_frames,
              io::sizeText(size0).c_str(), learner.retrainings(), refreshes.c_str(), undone.c_str(), accuracy_text.c_str(),
              fixedText(step_med, "%.1f ms").c_str(), fixedText(retrain_med, "%.0f ms").c_str());
  return 0;
}

}  // namespace terramap::app
