// terramap observe --video V | --frames DIR --output-dir D: terrain learned by watching (Yi, Song &
// Cho 2014 sec. 3). The frames go through terramap::Observer (motion, object classifier,
// tracker); after the last one the paths, the terrain data and the terrain SVM, and the scene
// (MOG2's background image) classified into background / sidewalk / road.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#ifdef TERRAMAP_HAVE_AVUTIL
extern "C" {
#include <libavutil/log.h>
}
#endif

#include "camera_module.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "progress.hpp"
#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/frame_source.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/video_header.hpp"
#include "terramap/observe/observer.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

namespace fs = std::filesystem;
using namespace terramap;

std::string sizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

/// Frames of a video file or of a folder of images, in order.

/// FFmpeg's log while a video is read (libavutil's, the one OpenCV's videoio uses): no line of it
/// reaches stderr (a damaged file gave 40 - 60 of them); messages of error level are counted and
/// the first is kept, so that terramap names a damaged video or frame in one line of its own.
/// OpenCV's own log is silenced for as long, too. FFmpeg may log from its decoding threads.
class FfmpegLog {
 public:
  FfmpegLog() : cv_level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) { install(); }
  ~FfmpegLog() {
#ifdef TERRAMAP_HAVE_AVUTIL
    av_log_set_callback(av_log_default_callback);
#endif
    cv::utils::logging::setLogLevel(cv_level_);
  }
  FfmpegLog(const FfmpegLog&) = delete;
  FfmpegLog& operator=(const FfmpegLog&) = delete;
  /// (Again: OpenCV sets FFmpeg's log up when it first opens a video.)
  void install() {
#ifdef TERRAMAP_HAVE_AVUTIL
    av_log_set_callback(&FfmpegLog::callback);
#endif
  }
  /// Error messages since the last take(); the first of them in `first`.
  size_t take(std::string& first) {
    std::lock_guard<std::mutex> lock(mutex());
    const size_t n = errors();
    first = firstMessage();
    errors() = 0;
    firstMessage().clear();
    return n;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static size_t& errors() {
    static size_t n = 0;
    return n;
  }
  static std::string& firstMessage() {
    static std::string s;
    return s;
  }
#ifdef TERRAMAP_HAVE_AVUTIL
  static void callback(void* avcl, int level, const char* fmt, va_list vl) {
    if (level > AV_LOG_ERROR) return;
    char buf[256];
    std::vsnprintf(buf, sizeof buf, fmt, vl);
    std::string raw = buf;
    while (!raw.empty() && (raw.back() == '\n' || raw.back() == '\r' || raw.back() == ' ' || raw.back() == '.'))
      raw.pop_back();
    if (raw.size() > 100) raw = raw.substr(0, 100) + "...";
    std::string m = cleanText(raw);
    const AVClass* c = avcl ? *static_cast<AVClass* const*>(avcl) : nullptr;
    if (c && c->item_name) m = cleanText(c->item_name(avcl)) + ": " + m;
    std::lock_guard<std::mutex> lock(mutex());
    if (errors()++ == 0) firstMessage() = m;
  }
#endif
  cv::utils::logging::LogLevel cv_level_;
};

std::string mpxText(uint64_t pixels) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", double(pixels) / 1e6);
  return b;
}

class VideoSource : public io::FrameSource {
 public:
  /// Opens the video, refusing what is not a regular file (a FIFO would block open() for ever)
  /// and frames of more than `max_pixels` as the container declares them (before any is decoded).
  VideoSource(const std::string& path, uint64_t max_pixels) : path_(path), max_pixels_(max_pixels) {
    std::error_code ec;
    if (!fs::exists(path, ec) && !fs::is_symlink(path, ec)) throw FileError(path, "no such file");
    if (fs::is_directory(path, ec)) throw FileError(path, "is a folder, not a video (use --frames for a folder of images)");
    io::requireRegularFile(path);
    // The size the container declares, before FFmpeg opens the file (it decodes frames to probe
    // the streams): an AVI or MP4 of frames over the limit is refused without decoding any.
    const io::VideoHeader vh = io::readVideoHeader(path);
    if (double(vh.width) * double(vh.height) > double(max_pixels))
      throw FileError(path, "the " + vh.container + " header declares " + std::to_string(vh.width) + "x" +
                                std::to_string(vh.height) + " frames (" + mpxText(uint64_t(vh.width) * uint64_t(vh.height)) +
                                " Mpx), more than the limit of " + mpxText(max_pixels) + " Mpx");
    cap_.open(path, cv::CAP_FFMPEG);
    log_.install();
    std::string first;
    const size_t errors = log_.take(first);
    if (!cap_.isOpened())
      throw FileError(path, "not a video OpenCV's FFmpeg backend can read" + (errors ? " (FFmpeg: " + first + ")" : std::string()));
    if (errors) header_damage_ = first;
    const double w = cap_.get(cv::CAP_PROP_FRAME_WIDTH), h = cap_.get(cv::CAP_PROP_FRAME_HEIGHT);
    if (w > 0 && h > 0 && w * h > double(max_pixels))
      throw FileError(path, "frames are " + std::to_string(int64_t(w)) + "x" + std::to_string(int64_t(h)) + " (" +
                                mpxText(uint64_t(w * h)) + " Mpx), more than the limit of " + mpxText(max_pixels) +
                                " Mpx");
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    expected_ = n > 0 && n < 1e9 ? size_t(n) : 0;
  }
  bool next(io::Frame& f, const io::FrameParts&) override {
    f = io::Frame{};
    f.index = read_;
    f.stamp = double(read_);
    f.name = std::to_string(read_);
    f.image_path = path_;
    cv::Mat& frame = f.image;
    const bool got = cap_.read(frame) && !frame.empty();
    std::string first;
    const size_t errors = log_.take(first);
    if (!got) return false;
    ++read_;
    if (errors) {
      if (damaged_++ == 0) {
        first_damaged_ = read_ - 1;
        first_damage_ = first;
      }
    }
    // A frame may declare another size than the container (MJPEG: each frame its own header).
    if (uint64_t(frame.cols) * uint64_t(frame.rows) > max_pixels_)
      throw FileError(path_, "frame " + std::to_string(read_ - 1) + " is " + sizeText(frame) + " (" +
                                 mpxText(uint64_t(frame.cols) * uint64_t(frame.rows)) + " Mpx), more than the limit of " +
                                 mpxText(max_pixels_) + " Mpx");
    if (frame.type() != CV_8UC3) {
      cv::Mat c;
      if (frame.channels() == 1) cv::merge(std::vector<cv::Mat>{frame, frame, frame}, c);
      else throw FileError(path_, "frame " + std::to_string(read_ - 1) + " is not 8-bit colour");
      frame = c;
    }
    return true;
  }
  size_t size() const override { return expected_; }
  std::string where() const override { return path_; }
  /// Warnings about damaged data FFmpeg decoded with concealment: the container's header, the
  /// first damaged frame and how many were ("" when none).
  std::string headerDamage() const {
    return header_damage_.empty() ? "" : path_ + ": damaged container data (FFmpeg: " + header_damage_ + ")";
  }
  std::string firstDamage() const {
    return damaged_ == 0 ? ""
                         : path_ + ": frame " + std::to_string(first_damaged_) +
                               ": damaged data, decoded with concealment (FFmpeg: " + first_damage_ + ")";
  }
  size_t damagedFrames() const { return damaged_; }
  size_t framesRead() const { return read_; }

 private:
  FfmpegLog log_;  // before cap_: FFmpeg's log is taken over before the video is opened
  std::string path_;
  uint64_t max_pixels_;
  cv::VideoCapture cap_;
  size_t expected_ = 0, read_ = 0, damaged_ = 0, first_damaged_ = 0;
  std::string header_damage_, first_damage_;
};

const char* roleOf(const TrackedObject& o, const PathParams& p) {
  if (o.observations < p.min_observations) return "noise";
  if (o.vote > 0) return "human";
  if (o.vote < 0) return "vehicle";
  return "undecided";
}

}  // namespace

int cameraObserve(int argc, char** argv) {
  cli::Args a = observeArgs();
  if (!a.parse(argc, argv)) return 0;
  const int inputs = int(a.has("video")) + int(a.has("frames")) + int(a.has("bag"));
  if (inputs > 1) throw cli::UsageError("--video, --frames and --bag are exclusive: give one of them, not several");
  if (inputs == 0) throw cli::UsageError("give one of --video, --frames and --bag");
  const io::BagSourceOptions bag_options = bagSourceOptions(a, a.has("bag"), {"image-topic"});
  if (!a.has("output-dir")) throw cli::UsageError("--output-dir is required");
  const std::string out_dir = a.str("output-dir");
  if (out_dir.empty()) throw cli::UsageError("--output-dir is empty");
  const std::string input = a.has("video") ? a.str("video") : a.has("bag") ? a.str("bag") : a.str("frames");
  const long max_frames = a.integer("max-frames");
  if (max_frames < 0) throw cli::UsageError("--max-frames must be >= 0, got " + a.str("max-frames"));
  ObserveParams p;
  applySettingFlags(a, observeSettings(), p);
  p.data.edge_threshold = p.terrain.edge_threshold;
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  const std::string model_path =
      objectModelPath(a.str("object-model"));

  // The inputs first (a FIFO, a folder of bad entries, a video of too large frames are refused
  // before the output folder is made).
  Timer t_all;
  const ObjectModel objects = readModelFile<ObjectModel>(model_path);
  std::unique_ptr<io::FrameSource> src;
  VideoSource* video = nullptr;
  if (a.has("video")) {
    auto v = std::make_unique<VideoSource>(input, io::kDefaultMaxImagePixels);
    video = v.get();
    src = std::move(v);
  } else if (a.has("bag")) {
    io::BagSourceOptions bo = bag_options;
    bo.max_frames = size_t(max_frames);
    src = std::make_unique<io::BagFrameSource>(input, bo);
  } else {
    src = io::openImageFolderSource(input);
  }

  io::OutputSet outs;
  outs.protect(input);
  outs.protect(model_path);
  outs.outputFolder(out_dir);
  const fs::path d(out_dir);
  auto target = [&](const char* n) { return (d / n).string(); };
  for (const char* n : {"terrain.png", "terrain_color.png", "paths.png", "background.png", "terrain.model", "tracks.csv",
                        "summary.json", "params.yaml"})
    outs.stage(target(n));

  size_t total = src->size();
  if (max_frames > 0 && (total == 0 || total > size_t(max_frames))) total = size_t(max_frames);

  Observer obs(p, objects);
  ProgressLine progress("observe", total);
  io::Frame f;
  cv::Mat first;
  size_t n = 0;
  Timer t_loop;
  if (video && !video->headerDamage().empty()) progress.note("warning: " + video->headerDamage());
  size_t damage_noted = 0;
  while ((max_frames == 0 || n < size_t(max_frames)) && src->next(f)) {
    throwIfInterrupted();
    const cv::Mat& frame = f.image;
    if (video && video->damagedFrames() > 0 && damage_noted == 0) {
      progress.note("warning: " + video->firstDamage());
      damage_noted = 1;
    }
    if (n == 0) first = frame.clone();
    else if (frame.size() != first.size())
      throw FileError(f.image_path, "frame " + std::to_string(n) + " is " + sizeText(frame) + ", frame 0 is " +
                                        sizeText(first));
    blameFile(f.image_path, [&] { obs.feed(frame); });
    ++n;
    if (n % 10 == 0 || n == total) {
      const PathMaps& pm = obs.paths();
      char extra[160];
      std::snprintf(extra, sizeof extra, "%zu objects, %zu humans, %zu vehicles, path span sidewalk %.2f road %.2f",
                    obs.tracker().objects().size(), pm.humans, pm.vehicles, pm.sidewalk_span, pm.road_span);
      progress.update(n, extra);
    }
  }
  progress.finish();
  if (video && video->damagedFrames() > 1)
    progress.note("warning: " + input + ": " + std::to_string(video->damagedFrames()) + " of " +
                  std::to_string(video->framesRead()) + " frames had damaged data (decoded with concealment)");
  const double loop_ms = t_loop.ms();
  if (n == 0) throw FileError(input, "no frame could be read");
  // A video that ends early is cut short (a truncated file), unless fewer frames were asked for.
  if (a.has("video") && src->size() > 0 && n < total && double(n) < 0.99 * double(total))
    throw FileError(input, "truncated: " + std::to_string(n) + " of the " + std::to_string(src->size()) +
                               " frames its header announces could be decoded (--max-frames " + std::to_string(n) +
                               " uses those)");
  if (first.cols < p.terrain.patch || first.rows < p.terrain.patch)
    throw FileError(input, "frames are " + sizeText(first) + ", smaller than a " + std::to_string(p.terrain.patch) +
                               "x" + std::to_string(p.terrain.patch) + " patch");

  TerrainModel model;
  cv::Mat terrain;
  const ObserveResult r = obs.finish(model, terrain);
  if (r.status != Status::kOk) throw FileError(input, r.message + "; no model written");

  const cv::Mat background = obs.background();
  const cv::Mat paths_picture = drawPathMaps(background, r.paths);
  std::string csv = "object,frame,x,y,observations,vote,role\n";
  for (const TrackedObject& o : obs.tracker().objects()) {
    const char* role = roleOf(o, p.path);
    for (size_t i = 0; i < o.path.size(); ++i) {
      char row[160];
      std::snprintf(row, sizeof row, "%d,%d,%.1f,%.1f,%d,%g,%s\n", o.id, o.frames[i], o.path[i].x, o.path[i].y,
                    o.observations, o.vote, role);
      csv += row;
    }
  }
  outs.write(target("terrain.png"), [&](const std::string& f) { io::writeImage(f, terrain); });
  outs.write(target("terrain_color.png"), [&](const std::string& f) { io::writeImage(f, terrainColorImage(terrain)); });
  outs.write(target("paths.png"), [&](const std::string& f) { io::writeImage(f, paths_picture); });
  outs.write(target("background.png"), [&](const std::string& f) { io::writeImage(f, background); });
  outs.write(target("terrain.model"), [&](const std::string& f) { io::writeTextFile(f, model.serialize()); });
  outs.write(target("tracks.csv"), [&](const std::string& f) { io::writeTextFile(f, csv); });

  std::string classes;
  for (int c : model.classes) classes += (classes.empty() ? "" : ", ") + std::string(terrainClassName(c));
  const double fps = loop_ms > 0 ? 1000.0 * double(n) / loop_ms : 0;
  Json j;
  j.beginObject();
  j.kv("command", "observe").kv("input", input).kv("object_model", model_path).kv("frames", n);
  j.key("image_size").beginArray().value(first.cols).value(first.rows).endArray();
  j.key("objects").beginObject().kv("tracked", r.objects).kv("humans", r.paths.humans)
      .kv("vehicles", r.paths.vehicles).kv("undecided", r.paths.undecided).kv("noise", r.paths.noise)
      .kv("blobs_person", r.classified[0]).kv("blobs_vehicle", r.classified[1]).kv("blobs_other", r.classified[2])
      .endObject();
  j.key("paths").beginObject().kv("sidewalk_pixels", r.paths.sidewalk_pixels).kv("road_pixels", r.paths.road_pixels)
      .kv("sidewalk_span", r.paths.sidewalk_span).kv("road_span", r.paths.road_span)
      .kv("sidewalk_usable", r.paths.sidewalkUsable(p.path)).kv("road_usable", r.paths.roadUsable(p.path))
      .endObject();
  j.key("terrain_data").beginObject().kv("background", r.data.patches[0]).kv("sidewalk", r.data.patches[1])
      .kv("road", r.data.patches[2]).kv("candidates", r.data.candidates).kv("clusters", r.data.clusters)
      .kv("background_clusters", r.data.background_clusters).endObject();
  j.key("model").beginObject().kv("two_class", r.two_class).kv("classes", classes).kv("C", r.train.C)
      .kv("gamma", r.train.gamma).kv("cv_accuracy", r.train.cv_accuracy).kv("support_vectors", r.train.support_vectors)
      .endObject();
  if (r.two_class)
    j.kv("note", std::string("only one path class was observed: a 2-class model (") + classes + ")");
  j.key("terrain_pixels").beginObject().kv("background", r.terrain.counts[0]).kv("sidewalk", r.terrain.counts[1])
      .kv("road", r.terrain.counts[2]).endObject();
  j.key("timing").beginObject().kv("loop_ms", loop_ms).kv("frames_per_s", fps)
      .kv("detect_ms", r.detect_ms).kv("classify_objects_ms", r.classify_ms).kv("track_ms", r.track_ms)
      .kv("paths_ms", r.paths_ms).kv("terrain_data_ms", r.data_ms).kv("train_ms", r.train_ms)
      .kv("classify_scene_ms", r.classify_scene_ms).kv("total_ms", t_all.ms()).endObject();
  j.endObject();
  outs.write(target("summary.json"), [&](const std::string& f) { io::writeTextFile(f, j.text()); });

  cli::ParamsYaml y;
  y.add("command", "observe");
  y.add(a.has("video") ? "video" : a.has("bag") ? "bag" : "frames", input);
  if (a.has("bag")) y.add("image_topic", bag_options.image_topic);
  y.add("object_model", model_path);
  y.add("max_frames", double(max_frames));
  for (const auto& s : observeSettings()) y.add(s, s.get(p));
  y.addYaml("terrain_classes", "{0: background, 1: sidewalk, 2: road}");
  outs.write(target("params.yaml"), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();

  std::printf("observe: %zu frames %s, %.1f frames/s; %zu objects tracked: %zu humans, %zu vehicles, %zu undecided, "
              "%zu noise\n",
              n, sizeText(first).c_str(), fps, r.objects, r.paths.humans, r.paths.vehicles, r.paths.undecided,
              r.paths.noise);
  std::printf("paths: sidewalk span %.2f (%s), road span %.2f (%s) of the image diagonal\n", r.paths.sidewalk_span,
              r.paths.sidewalkUsable(p.path) ? "usable" : "not usable", r.paths.road_span,
              r.paths.roadUsable(p.path) ? "usable" : "not usable");
  std::printf("terrain data: background %zu, sidewalk %zu, road %zu patches (%zu of %zu clusters background)\n",
              r.data.patches[0], r.data.patches[1], r.data.patches[2], r.data.background_clusters, r.data.clusters);
  std::printf("terrain model: %s (%s), C %g gamma %g, cross-validation %.4f%s\n", r.two_class ? "2-class" : "3-class",
              classes.c_str(), r.train.C, r.train.gamma, r.train.cv_accuracy,
              r.two_class ? "; only one path class observed" : "");
  std::printf("scene: background %zu, sidewalk %zu, road %zu pixels -> %s; %.0f ms\n", r.terrain.counts[0],
              r.terrain.counts[1], r.terrain.counts[2], out_dir.c_str(), t_all.ms());
  return 0;
}

}  // namespace terramap::app
