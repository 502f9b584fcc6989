#include "terramap/pipeline/rgbd_mapper.hpp"
#include "terramap/pipeline/rgbd_mapper_settings.hpp"

#include <utility>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<RgbdMapperParams>& rgbdMapperSettings() {
  using P = RgbdMapperParams;
  static const Settings<P> t = [] {
    const auto& d = rgbdMapperSettingInfo();
    const auto map = [](const char* key) {
      return setting::member<P>(*findSetting(semanticMapSettings(), key), [](auto& p) -> auto& { return p.map; });
    };
    Settings<P> v = {
        map("voxel"), map("map_max_depth"), map("pixel_stride"),  // the map's own settings, through the map
        setting::bound<P>(d, "map_every", [](auto& p) -> auto& { return p.map_every; }),
        setting::bound<P>(d, "label_every", [](auto& p) -> auto& { return p.label_every; }),
    };
    require(v.size() == d.size(), "rgbdMapperSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void RgbdMapperParams::validate() const {
  odometry.validate();
  map.validate();
  checkSettings(rgbdMapperSettings(), *this);  // map_every, label_every, from their descriptions
}

namespace {

/// Per-pixel map classes of one frame: the ground plane splits ground from obstacles; with a
/// terrain classifier each ground region takes its majority terrain class (MaxWins). Empty when
/// no ground plane is in view (obstacles cannot be told from ground: colour only).
cv::Mat frameLabels(const cv::Mat& color, const cv::Mat& depth, const PinholeIntrinsics& K,
                    const VDisparityParams& vp, TerrainClassifier* terrain, RgbdMapperPrepared& out) {
  cv::Mat pixel_class;
  Timer t;
  out.plane = estimateGroundPlane(depth, K, vp, &pixel_class);
  if (out.plane.status != Status::kOk) {
    out.label_ms = t.ms();
    return cv::Mat();
  }
  cv::Mat terrain_px;
  if (terrain) {
    Timer tt;
    terrain->classify(color, terrain_px);
    out.terrain_ms = tt.ms();
    terrain_px = maxWinsTerrain(pixel_class, terrain_px);
  }
  cv::Mat labels(depth.size(), CV_8UC1, cv::Scalar(kMapUnknown));
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* pc = pixel_class.ptr<uint8_t>(y);
    const uint8_t* tp = terrain ? terrain_px.ptr<uint8_t>(y) : nullptr;
    uint8_t* l = labels.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (pc[x] == kPixelObstacle) l[x] = kMapObstacle;
      else if (pc[x] == kPixelGround) l[x] = tp ? (tp[x] <= kMapRoad ? tp[x] : uint8_t(kMapGround)) : uint8_t(kMapGround);
    }
  }
  out.label_ms = t.ms();
  return labels;
}

const RgbdMapperParams& validated(const RgbdMapperParams& p) {
  p.validate();
  return p;
}

}  // namespace

RgbdMapper::RgbdMapper(const PinholeIntrinsics& intrinsics, const RgbdMapperParams& params,
                       std::unique_ptr<TerrainClassifier> terrain)
    : K_(intrinsics),
      params_(validated(params)),
      terrain_(std::move(terrain)),
      odometry_(intrinsics, params.odometry),
      map_(params.map) {
  K_.validate();
}

RgbdMapper::~RgbdMapper() = default;

RgbdMapperPrepared RgbdMapper::prepare(const cv::Mat& color, const cv::Mat& depth, double stamp) {
  const size_t k = prepared_.load();
  require(k <= committed_.load() + 1, "rgbd mapper: frame " + std::to_string(k) +
                                          " prepared while two frames wait for commit()");
  RgbdMapperPrepared f;
  f.index = k;
  f.stamp = stamp;
  f.color = color;
  f.depth = depth;
  f.slot = int(k % 2);
  odometry_.prepare(color, depth, slots_[f.slot]);  // checks the types and sizes
  f.usable_depth = cv::countNonZero((depth > 0.f) & (depth <= float(params_.map.max_depth_m))) > 0;  // NaN, inf: false
  const size_t m = size_t(params_.map_every), l = size_t(params_.label_every);
  if (k % m == 0 && (k / m) % l == 0) {
    f.labels = frameLabels(color, depth, K_, params_.vdisparity, terrain_.get(), f);
    f.labelled = true;
  }
  prepared_.store(k + 1);
  return f;
}

RgbdMapperFrame RgbdMapper::commit(RgbdMapperPrepared&& f) {
  require(f.slot >= 0 && f.index == committed_.load() && f.index < prepared_.load(),
          "rgbd mapper: commit() of frame " + std::to_string(f.index) + ", expected frame " +
              std::to_string(committed_.load()) + " (frames are committed in the order prepared)");
  RgbdMapperFrame r;
  r.index = f.index;
  r.stamp = f.stamp;
  r.labelled = f.labelled;
  r.plane = f.plane;
  r.usable_depth = f.usable_depth;
  r.label_ms = f.label_ms;
  r.terrain_ms = f.terrain_ms;
  r.odometry = odometry_.step(slots_[f.slot]);
  committed_.store(f.index + 1);
  if (r.odometry.status == Status::kFailed) return r;
  Timer tf;
  if (f.index % size_t(params_.map_every) == 0) {
    map_.integrate(f.color, f.depth, f.labels, K_, r.odometry.T_world_cam);
    r.fused = true;
  }
  r.fuse_ms = tf.ms();
  poses_.push_back({f.stamp, r.odometry.T_world_cam});
  return r;
}

RgbdMapperFrame RgbdMapper::step(const cv::Mat& color, const cv::Mat& depth, double stamp) {
  return commit(prepare(color, depth, stamp));
}

const SemanticVoxelMap& RgbdMapper::map() const { return map_; }
const std::vector<TrajectoryPose>& RgbdMapper::trajectory() const { return poses_; }
const PinholeIntrinsics& RgbdMapper::intrinsics() const { return K_; }
const RgbdMapperParams& RgbdMapper::params() const { return params_; }
bool RgbdMapper::hasTerrain() const { return terrain_ != nullptr; }

}  // namespace terramap
