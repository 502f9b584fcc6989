// The 3D semantic map (Yi, Song & Cho 2014 sec. 4, 5.3): a voxel hash map with per-voxel mean
// position, mean colour and label votes. Open addressing (linear probing) on a packed 63-bit
// voxel key: a frame of 640x480 at stride 2 (76800 points) is one hash probe a point.
#include "terramap/mapping/semantic_map.hpp"
#include "terramap/mapping/semantic_map_settings.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {
constexpr int kVotes = 5;  // kMapBackground .. kMapGround
constexpr int64_t kBias = int64_t(1) << 20;  // 21 bits a coordinate: +-1048576 voxels
constexpr uint64_t kEmpty = ~uint64_t(0);

uint64_t packKey(int64_t x, int64_t y, int64_t z) {
  return (uint64_t(x + kBias) << 42) | (uint64_t(y + kBias) << 21) | uint64_t(z + kBias);
}
uint64_t mix(uint64_t k) {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}
}  // namespace

std::array<uint8_t, 3> mapClassColorBgr(uint8_t cls) {
  switch (cls) {
    case kMapRoad: return {255, 0, 0};          // blue (Fig. 11)
    case kMapSidewalk: return {0, 200, 0};      // green
    case kMapObstacle: return {0, 0, 255};      // red
    case kMapGround: return {200, 200, 200};    // light grey: ground without a terrain class
    case kMapBackground: return {0, 140, 140};  // dark yellow: background terrain on the ground
    default: return {128, 128, 128};            // unknown
  }
}

const char* mapClassName(uint8_t cls) {
  switch (cls) {
    case kMapBackground: return "background";
    case kMapSidewalk: return "sidewalk";
    case kMapRoad: return "road";
    case kMapObstacle: return "obstacle";
    case kMapGround: return "ground";
    default: return "unknown";
  }
}

const Settings<SemanticMapParams>& semanticMapSettings() {
  using P = SemanticMapParams;
  static const Settings<P> t = [] {
    const auto& d = semanticMapSettingInfo();
    return Settings<P>{
        setting::bound<P>(d, "voxel", [](auto& p) -> auto& { return p.voxel_m; }),
        setting::bound<P>(d, "map_max_depth", [](auto& p) -> auto& { return p.max_depth_m; }),
        setting::bound<P>(d, "pixel_stride", [](auto& p) -> auto& { return p.pixel_stride; }),
    };
  }();
  return t;
}

void SemanticMapParams::validate() const {
  checkSettings(semanticMapSettings(), *this);  // each setting's range, from its description
}

struct SemanticVoxelMap::Impl {
  SemanticMapParams p;
  struct Voxel {
    int32_t ix, iy, iz;
    double sx = 0, sy = 0, sz = 0;  // position sums (m)
    uint32_t sb = 0, sg = 0, sr = 0;
    uint32_t n = 0;
    std::array<uint32_t, kVotes> votes{};
  };
  std::vector<Voxel> voxels;
  struct Slot {
    uint64_t key = kEmpty;
    uint32_t index = 0;  // into voxels
  };
  std::vector<Slot> slots;  // open addressing, linear probing, at most half full
  size_t mask = 0;

  void rehash(size_t cap) {
    slots.assign(cap, Slot());
    mask = cap - 1;
    for (uint32_t i = 0; i < voxels.size(); ++i) {
      const Voxel& v = voxels[i];
      const uint64_t k = packKey(v.ix, v.iy, v.iz);
      size_t h = mix(k) & mask;
      while (slots[h].key != kEmpty) h = (h + 1) & mask;
      slots[h] = {k, i};
    }
  }

  uint32_t index(int64_t x, int64_t y, int64_t z) {
    if ((voxels.size() + 1) * 2 > slots.size()) rehash(std::max<size_t>(1 << 16, slots.size() * 2));
    const uint64_t k = packKey(x, y, z);
    size_t h = mix(k) & mask;
    while (slots[h].key != kEmpty) {
      if (slots[h].key == k) return slots[h].index;
      h = (h + 1) & mask;
    }
    slots[h] = {k, uint32_t(voxels.size())};
    Voxel v;
    v.ix = int32_t(x);
    v.iy = int32_t(y);
    v.iz = int32_t(z);
    voxels.push_back(v);
    return uint32_t(voxels.size() - 1);
  }
};

SemanticVoxelMap::SemanticVoxelMap(const SemanticMapParams& params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->p = params;
}

SemanticVoxelMap::~SemanticVoxelMap() = default;

const SemanticMapParams& SemanticVoxelMap::params() const { return impl_->p; }

void SemanticVoxelMap::integrate(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& labels,
                                 const PinholeIntrinsics& K, const Eigen::Isometry3d& T_world_cam) {
  K.validate();
  require(!depth.empty() && depth.type() == CV_32FC1, "semantic map: depth must be CV_32FC1 (metres)");
  require(depth.cols == K.width && depth.rows == K.height, "semantic map: depth size differs from the intrinsics");
  require(color.type() == CV_8UC3 && color.size() == depth.size(), "semantic map: color must be CV_8UC3 of the depth size");
  require(labels.empty() || (labels.type() == CV_8UC1 && labels.size() == depth.size()),
          "semantic map: labels must be empty or CV_8UC1 of the depth size");
  require(T_world_cam.matrix().allFinite(), "semantic map: the pose is not finite");
  Impl& m = *impl_;
  const double inv = 1.0 / m.p.voxel_m;
  const Eigen::Matrix3d R = T_world_cam.linear();
  const Eigen::Vector3d t = T_world_cam.translation();
  const int s = m.p.pixel_stride;
  const float zmax = float(m.p.max_depth_m);
  uint64_t last_key = kEmpty;
  uint32_t last = 0;
  std::vector<double> xu(size_t(depth.cols));
  for (int u = 0; u < depth.cols; ++u) xu[size_t(u)] = (u - K.cx) / K.fx;
  const Eigen::Vector3d r0 = R.col(0);
  for (int v = 0; v < depth.rows; v += s) {
    const float* z = depth.ptr<float>(v);
    const cv::Vec3b* c = color.ptr<cv::Vec3b>(v);
    const uint8_t* l = labels.empty() ? nullptr : labels.ptr<uint8_t>(v);
    const Eigen::Vector3d base = R.col(1) * ((v - K.cy) / K.fy) + R.col(2);  // R * ray, less its x part
    for (int u = 0; u < depth.cols; u += s) {
      const float zz = z[u];
      if (!(zz > 0 && zz <= zmax)) continue;  // also NaN
      const Eigen::Vector3d X = double(zz) * (base + xu[size_t(u)] * r0) + t;  // R * (z ray) + t
      const Eigen::Vector3d q = (X * inv).array().floor();
      if (!(q.cwiseAbs().maxCoeff() < double(kBias - 1))) continue;
      // Neighbouring pixels mostly fall into the voxel of the previous one: skip the hash then.
      const uint64_t key = packKey(int64_t(q.x()), int64_t(q.y()), int64_t(q.z()));
      if (key != last_key) {
        last_key = key;
        last = m.index(int64_t(q.x()), int64_t(q.y()), int64_t(q.z()));
      }
      Impl::Voxel& vx = m.voxels[last];
      vx.sx += X.x();
      vx.sy += X.y();
      vx.sz += X.z();
      vx.sb += c[u][0];
      vx.sg += c[u][1];
      vx.sr += c[u][2];
      ++vx.n;
      if (l && l[u] < kVotes) ++vx.votes[l[u]];
    }
  }
}

size_t SemanticVoxelMap::voxels() const { return impl_->voxels.size(); }

std::vector<MapPoint> SemanticVoxelMap::points() const {
  const auto& vs = impl_->voxels;
  std::vector<uint32_t> order(vs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const auto& p = vs[a];
    const auto& q = vs[b];
    if (p.ix != q.ix) return p.ix < q.ix;
    if (p.iy != q.iy) return p.iy < q.iy;
    return p.iz < q.iz;
  });
  std::vector<MapPoint> out;
  out.reserve(vs.size());
  for (uint32_t i : order) {
    const auto& v = vs[i];
    MapPoint p;
    p.x = float(v.sx / v.n);
    p.y = float(v.sy / v.n);
    p.z = float(v.sz / v.n);
    p.b = uint8_t((v.sb + v.n / 2) / v.n);
    p.g = uint8_t((v.sg + v.n / 2) / v.n);
    p.r = uint8_t((v.sr + v.n / 2) / v.n);
    p.observations = v.n;
    uint32_t best = 0;
    for (int c = 0; c < kVotes; ++c)
      if (v.votes[c] > best) {  // strict: a tie keeps the lower class id
        best = v.votes[c];
        p.label = uint8_t(c);
      }
    out.push_back(p);
  }
  return out;
}

void SemanticVoxelMap::clear() {
  impl_->voxels.clear();
  impl_->slots.clear();
  impl_->mask = 0;
}

}  // namespace terramap
