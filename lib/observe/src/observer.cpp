#include "terramap/observe/observer.hpp"
#include "terramap/observe/observe_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<ObserveParams>& observeSettings() {
  using P = ObserveParams;
  static const Settings<P> t = [] {
    // Each flag is a part's own setting (its description and field), reached through the part.
    const auto part = [](const auto& table, const std::string& key, auto access) {
      return setting::member<P>(*findSetting(table, key), access);
    };
    const auto motion = [](auto& p) -> auto& { return p.motion; };
    const auto tracker = [](auto& p) -> auto& { return p.tracker; };
    const auto path = [](auto& p) -> auto& { return p.path; };
    const auto data = [](auto& p) -> auto& { return p.data; };
    Settings<P> v;
    for (const SettingInfo& i : observeSettingInfo()) {
      if (findSetting(motionSettings(), i.key)) v.push_back(part(motionSettings(), i.key, motion));
      else if (findSetting(trackerSettings(), i.key)) v.push_back(part(trackerSettings(), i.key, tracker));
      else if (findSetting(pathSettings(), i.key)) v.push_back(part(pathSettings(), i.key, path));
      else if (i.key == "crop_margin")
        v.push_back(setting::bound<P>(observeSettingInfo(), "crop_margin", [](auto& p) -> auto& { return p.crop_margin; }));
      else if (i.key == "skip_border_blobs")
        v.push_back(setting::bound<P>(observeSettingInfo(), i.key, [](auto& p) -> auto& { return p.skip_border_blobs; }));
      else if (i.key == "seed") {
        // One seed for the patch sampling and the terrain classifier's folds.
        Setting<P> seed = setting::bound<P>(observeSettingInfo(), "seed", [](auto& p) -> auto& { return p.data.seed; });
        seed.set = [](P& p, const SettingValue& x) { p.data.seed = p.terrain.seed = unsigned(std::get<int64_t>(x)); };
        v.push_back(std::move(seed));
      } else if (findSetting(terrainDataSettings(), i.key)) v.push_back(part(terrainDataSettings(), i.key, data));
    }
    require(v.size() == observeSettingInfo().size(), "observeSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void ObserveParams::validate() const {
  motion.validate();
  tracker.validate();
  path.validate();
  data.validate();
  terrain.validate();
  checkSettings(observeSettings(), *this);  // crop_margin (the parts check their own above)
  require(data.patch == terrain.patch, "observe: the terrain data's patch must equal the terrain classifier's");
}

Observer::Observer(const ObserveParams& params, const ObjectModel& objects)
    : params_((params.validate(), params)), objects_(objects), detector_(params.motion), tracker_(params.tracker) {}

ObserveFrameResult Observer::feed(const cv::Mat& bgr8) {
  ObserveFrameResult r;
  Timer t;
  const std::vector<Blob> blobs = detector_.detect(bgr8, &r.motion);
  if (frames_ == 0) size_ = bgr8.size();
  ++frames_;
  const double detect = t.lap();
  // §3.2: every blob is classified; its vote accumulates in its object (eq. 4).
  std::vector<double> votes(blobs.size(), 0.0);
  const cv::Rect image(0, 0, bgr8.cols, bgr8.rows);
  for (size_t i = 0; i < blobs.size(); ++i) {
    const cv::Rect& b = blobs[i].box;
    if (params_.skip_border_blobs &&
        (b.x <= 0 || b.y <= 0 || b.x + b.width >= bgr8.cols || b.y + b.height >= bgr8.rows))
      continue;
    const int mx = int(std::lround(params_.crop_margin * b.width)), my = int(std::lround(params_.crop_margin * b.height));
    const cv::Rect grown = cv::Rect(b.x - mx, b.y - my, b.width + 2 * mx, b.height + 2 * my) & image;
    if (grown.width < 2 || grown.height < 2) continue;
    const int cls = objects_.classify(bgr8(grown), cv::Mat());
    votes[i] = objectVote(cls);
    ++r.classified;
    if (cls >= 0 && cls < 3) ++r.classes[size_t(cls)];
  }
  const double classify = t.lap();
  r.tracker = tracker_.update(int(frames_ - 1), blobs, votes);
  // Algorithm 1 step 3: path extraction is due whenever an object's observations reach a
  // multiple of T; it runs when the paths are next asked for (paths(), finish()).
  if (!r.tracker.due.empty()) paths_due_ = true;
  const double track = t.lap();
  for (int c = 0; c < 3; ++c) classified_[size_t(c)] += r.classes[size_t(c)];
  r.classify_ms = classify;
  detect_ms_ += detect;
  classify_ms_ += classify;
  track_ms_ += track;
  r.total_ms = t.ms();
  return r;
}

const PathMaps& Observer::paths() const {
  if (paths_due_) {
    paths_ = extractPaths(tracker_.objects(), size_, params_.path);
    paths_due_ = false;
  }
  return paths_;
}

namespace {
std::string spanText(double span) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", span);
  return b;
}
}  // namespace

ObserveResult Observer::finish(TerrainModel& model, cv::Mat& terrain) {
  ObserveResult r;
  r.frames = frames_;
  r.objects = tracker_.objects().size();
  r.classified = classified_;
  r.detect_ms = detect_ms_;
  r.classify_ms = classify_ms_;
  r.track_ms = track_ms_;
  model = TerrainModel();
  terrain.release();
  patches_.clear();
  if (frames_ == 0) {
    r.status = Status::kFailed;
    r.message = "no frames";
    return r;
  }
  Timer t;
  // The last extraction also takes the observations since each object's last multiple of T.
  paths_ = extractPaths(tracker_.objects(), size_, params_.path);
  paths_due_ = false;
  r.paths = paths_;
  r.paths_ms = t.lap();
  const PathParams& pp = params_.path;
  const bool sidewalk = r.paths.sidewalkUsable(pp), road = r.paths.roadUsable(pp);
  if (!sidewalk && !road) {
    r.status = Status::kFailed;
    r.message = "not enough paths observed: " + std::to_string(r.paths.humans) + " humans and " +
                std::to_string(r.paths.vehicles) + " vehicles seen over " + std::to_string(pp.min_observations) +
                "+ frames; their paths span " + spanText(r.paths.sidewalk_span) + " (sidewalk) and " +
                spanText(r.paths.road_span) + " (road) of the image diagonal, " + spanText(pp.min_span) + " needed";
    return r;
  }
  const cv::Mat scene = detector_.backgroundImage();
  patches_ = sampleTerrainData(scene, r.paths, pp, params_.data, &r.data);
  r.data_ms = t.lap();
  if (r.data.status == Status::kFailed) {
    r.status = Status::kFailed;
    r.message = "terrain data: " + r.data.message;
    patches_.clear();
    return r;
  }
  r.train = trainTerrainModel(scene, patches_, params_.terrain, model);
  r.train_ms = t.lap();
  if (r.train.status != Status::kOk) {
    r.status = Status::kFailed;
    r.message = "terrain classifier: " + r.train.message;
    model = TerrainModel();
    return r;
  }
  r.two_class = model.twoClass();
  terrain = classifyTerrainDense(scene, model, &r.terrain);
  r.classify_scene_ms = t.lap();
  r.status = Status::kOk;
  return r;
}

}  // namespace terramap
