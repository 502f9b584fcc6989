#include "terramap/io/ros_tf.hpp"

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"

namespace terramap::io {

namespace {

/// A minimal reader of the fields a TransformStamped holds, in either encoding (the same
/// rules as ros_messages.cpp's: CDR aligned from the end of its 4-byte header).
class TfReader {
 public:
  TfReader(const uint8_t* d, size_t n, MessageEncoding enc) : d_(d), n_(n), cdr_(enc == MessageEncoding::Cdr) {
    if (cdr_) {
      if (n < 4 || d[0] != 0 || d[1] > 3) throw Error("TFMessage: not a CDR message");
      swap_ = (d[1] & 1) == 0;
      at_ = origin_ = 4;
    }
  }
  void align(size_t k) {
    if (!cdr_) return;
    const size_t pad = (k - (at_ - origin_) % k) % k;
    at_ = pad > n_ - at_ ? n_ : at_ + pad;
  }
  const uint8_t* take(size_t k) {
    if (k > n_ - at_) throw Error("TFMessage: the message ends inside a transform");
    const uint8_t* p = d_ + at_;
    at_ += k;
    return p;
  }
  template <class T>
  T num() {
    align(sizeof(T));
    uint8_t b[sizeof(T)];
    std::memcpy(b, take(sizeof(T)), sizeof(T));
    if (swap_)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::string str() {
    const uint32_t k = num<uint32_t>();
    const uint8_t* p = take(k);
    if (cdr_) {
      if (k == 0 || p[k - 1] != 0) throw Error("TFMessage: a frame name lacks its terminating NUL");
      return std::string(reinterpret_cast<const char*>(p), k - 1);
    }
    return std::string(reinterpret_cast<const char*>(p), k);
  }
  size_t left() const { return n_ - at_; }
  bool cdr() const { return cdr_; }

 private:
  const uint8_t* d_;
  size_t n_, at_ = 0, origin_ = 0;
  bool cdr_, swap_ = false;
};

}  // namespace

std::vector<RosTransform> decodeTfMessage(const uint8_t* data, size_t size, MessageEncoding encoding) {
  TfReader r(data, size, encoding);
  const uint32_t n = r.num<uint32_t>();
  // A transform takes at least 7 doubles and its header and frame names.
  if (uint64_t(n) * 64 > r.left()) throw Error("TFMessage: " + std::to_string(n) + " transforms do not fit in the message");
  std::vector<RosTransform> out(n);
  for (RosTransform& t : out) {
    if (!r.cdr()) r.num<uint32_t>();  // seq
    const uint32_t sec = r.num<uint32_t>(), nsec = r.num<uint32_t>();
    t.stamp_ns = uint64_t(sec) * 1000000000ull + nsec;
    t.parent = r.str();
    t.child = r.str();
    double v[7];
    for (double& x : v) x = r.num<double>();
    for (double x : v)
      if (!std::isfinite(x)) throw Error("TFMessage: transform " + cleanText(t.parent) + " -> " + cleanText(t.child) + " is not finite");
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw Error("TFMessage: transform " + cleanText(t.parent) + " -> " + cleanText(t.child) +
                  " has a rotation that is not a unit quaternion (norm " + std::to_string(q.norm()) + ")");
    q.normalize();
    t.T_parent_child = Eigen::Isometry3d::Identity();
    t.T_parent_child.linear() = q.toRotationMatrix();
    t.T_parent_child.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    // tf frame names may start with '/' (ROS 1 tf, not tf2): the same frame.
    for (std::string* s : {&t.parent, &t.child})
      if (!s->empty() && (*s)[0] == '/') s->erase(0, 1);
  }
  return out;
}

std::vector<RosTransform> readBagTransforms(Bag& bag, const std::string& topic, const std::string& flag) {
  requireTopic(bag, topic, {"tf2_msgs/TFMessage", "tf/tfMessage"}, flag);
  bag.select({topic});
  std::vector<RosTransform> all;
  BagMessage m;
  while (bag.next(m)) {
    try {
      for (RosTransform& t : decodeTfMessage(m.data.data(), m.data.size(), m.encoding)) all.push_back(std::move(t));
    } catch (const FileError&) {
      throw;
    } catch (const Error& e) {
      throw FileError(bag.path(), "topic " + cleanText(topic) + " message " + std::to_string(m.index) + ": " + e.what());
    }
  }
  return all;
}

std::optional<Eigen::Isometry3d> lookupTransform(const std::vector<RosTransform>& tfs, const std::string& to_frame,
                                                 const std::string& from_frame) {
  const auto bare = [](std::string s) {
    if (!s.empty() && s[0] == '/') s.erase(0, 1);
    return s;
  };
  const std::string to = bare(to_frame), from = bare(from_frame);
  // Edges both ways: T maps points of the edge's second frame into its first.
  std::map<std::string, std::vector<std::pair<std::string, Eigen::Isometry3d>>> next;
  std::map<std::pair<std::string, std::string>, Eigen::Isometry3d> latest;  // a frame pair given twice: the last
  for (const RosTransform& t : tfs) latest[{t.parent, t.child}] = t.T_parent_child;
  for (const auto& [pc, T] : latest) {
    next[pc.first].push_back({pc.second, T});
    next[pc.second].push_back({pc.first, T.inverse()});
  }
  // Breadth-first from `to`: T_to_x for every frame reached.
  std::map<std::string, Eigen::Isometry3d> T_to;
  T_to[to] = Eigen::Isometry3d::Identity();
  std::vector<std::string> queue = {to};
  for (size_t k = 0; k < queue.size(); ++k) {
    const std::string x = queue[k];
    if (x == from) return T_to[x];
    for (const auto& [y, T_xy] : next[x]) {
      if (T_to.count(y)) continue;
      T_to[y] = T_to[x] * T_xy;
      queue.push_back(y);
    }
  }
  return std::nullopt;
}

CameraModel cameraFromCameraInfo(const CameraInfoMessage& info, const Eigen::Isometry3d& T_cam_lidar) {
  CameraModel c;
  c.width = int(info.width);
  c.height = int(info.height);
  c.fx = info.K[0];
  c.skew = info.K[1];
  c.cx = info.K[2];
  c.fy = info.K[4];
  c.cy = info.K[5];
  c.R_cam_lidar = T_cam_lidar.linear();
  c.t_cam_lidar = T_cam_lidar.translation();
  bool distorted = false;
  for (double d : info.D) distorted |= d != 0.0;
  if (distorted) {
    const auto d = [&](size_t i) { return i < info.D.size() ? info.D[i] : 0.0; };
    c.k1 = d(0), c.k2 = d(1), c.p1 = d(2), c.p2 = d(3), c.k3 = d(4);
  } else {
    Eigen::Matrix<double, 3, 4> P;
    Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) P(i, j) = info.P[size_t(4 * i + j)];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = info.R[size_t(3 * i + j)];
    if (R.topLeftCorner<3, 3>().isZero()) R.topLeftCorner<3, 3>().setIdentity();  // an unset R: none
    if (P.isZero()) {  // an unset P: K with no translation
      P.setZero();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) P(i, j) = info.K[size_t(3 * i + j)];
    }
    c.P = P * R * T_cam_lidar.matrix();
  }
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(std::string("CameraInfo with the LIDAR pose: ") + e.what());
  }
  return c;
}

}  // namespace terramap::io
