// terramap's camera pipelines for Python (_terramap_camera: OpenCV, loaded by the terramap package
// on first use, so that `import terramap` for the LIDAR pipeline does not load OpenCV): the
// self-supervised chain and its visual model (Zhou et al. 2012 sec. 6), online learning (sec. 7),
// RGB-D odometry (Yi et al. 2014 Algorithm 3), and terrain learned by watching (Algorithms 1-2).
// A thin layer over the library's Params / Result APIs (bindings.hpp): keyword arguments from the
// settings tables, numpy arrays in and out. Images are RGB as numpy users hold them; OpenCV's
// BGR stays inside.
#include "bindings.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/geometry/camera.hpp"
#include "terramap/geometry/pinhole.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/image.hpp"
#include "terramap/mapping/rgbd_odometry.hpp"
#include "terramap/mapping/rgbd_odometry_params.hpp"
#include "terramap/observe/object_classifier.hpp"
#include "terramap/observe/observer.hpp"
#include "terramap/pipeline/online.hpp"
#include "terramap/pipeline/rgbd_mapper.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "terramap/pipeline/sim_folders.hpp"
#include "terramap/sim/sim_settings.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/visual_classifier.hpp"
#include "terramap/vision/visual_features.hpp"

using namespace terramap;
using namespace terramap::bindings;

namespace {

std::string shapeText(const py::array& a) { return py::str(a.attr("shape")); }

// ---------------------------------------------------------------------------------------------
// Images in and out.

/// An (H, W, 3) uint8 RGB or (H, W) uint8 grey array as the CV_8UC3 BGR image the library takes
/// (one copy: the channel order differs).
cv::Mat bgrFromArray(const py::array& a, const std::string& fn, const char* name, int min_side = 2) {
  if (!py::isinstance<py::array_t<uint8_t>>(a))
    throw py::type_error(fn + "(): " + name + " must be a uint8 array, got " + std::string(py::str(a.dtype())));
  const bool rgb = a.ndim() == 3 && a.shape(2) == 3, grey = a.ndim() == 2;
  if (!rgb && !grey)
    throw py::value_error(fn + "(): " + name + " must be (H, W, 3) RGB or (H, W) grey, got shape " + shapeText(a));
  if (a.shape(0) < min_side || a.shape(1) < min_side)
    throw py::value_error(fn + "(): " + name + " must be at least " + std::to_string(min_side) + "x" + std::to_string(min_side) +
                          " pixels, got " + std::to_string(a.shape(1)) + "x" + std::to_string(a.shape(0)));
  if (a.shape(0) > 100000 || a.shape(1) > 100000 || a.shape(0) * a.shape(1) > 268435456)
    throw py::value_error(fn + "(): " + name + " is " + std::to_string(a.shape(1)) + "x" + std::to_string(a.shape(0)) +
                          ", larger than the readers take (256 Mpx)");
  const auto c = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const cv::Mat view(int(a.shape(0)), int(a.shape(1)), rgb ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(c.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, rgb ? cv::COLOR_RGB2BGR : cv::COLOR_GRAY2BGR);
  return bgr;
}

/// A CV_8UC1 / CV_32FC1 image as an (H, W) array without a copy: the array keeps the image's
/// buffer alive (cv::Mat's reference count) and frees it when Python drops it. CV_8UC3 (BGR)
/// becomes an (H, W, 3) RGB copy.
py::array arrayOf(const cv::Mat& m) {
  if (m.empty()) return py::array_t<uint8_t>(std::vector<py::ssize_t>{0, 0});
  if (m.type() == CV_8UC3) {
    py::array_t<uint8_t> out({py::ssize_t(m.rows), py::ssize_t(m.cols), py::ssize_t(3)});
    cv::Mat dst(m.rows, m.cols, CV_8UC3, out.mutable_data());
    cv::cvtColor(m, dst, cv::COLOR_BGR2RGB);
    return std::move(out);
  }
  require(m.type() == CV_8UC1 || m.type() == CV_32FC1, "arrayOf: an image of another type");
  auto* keep = new cv::Mat(m);  // shares the buffer
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const std::vector<py::ssize_t> shape = {m.rows, m.cols};
  const std::vector<py::ssize_t> strides = {py::ssize_t(m.step[0]), py::ssize_t(m.elemSize())};
  if (m.type() == CV_8UC1) return py::array_t<uint8_t>(shape, strides, keep->ptr<uint8_t>(), owner);
  return py::array_t<float>(shape, strides, keep->ptr<float>(), owner);
}

/// Depth as CV_32FC1 metres (0 = none): (H, W) uint16 divided by depth_scale (units a metre), or
/// float32 metres as given.
cv::Mat depthFromArray(const py::array& a, double depth_scale, const std::string& fn) {
  if (a.ndim() != 2) throw py::value_error(fn + "(): depth must be an (H, W) array, got shape " + shapeText(a));
  if (py::isinstance<py::array_t<uint16_t>>(a)) {
    if (!(depth_scale > 0) || !std::isfinite(depth_scale))
      throw py::value_error(fn + "(): depth_scale must be > 0 (units a metre), got " + setting::numberText(depth_scale));
    const auto c = py::array_t<uint16_t, py::array::c_style>::ensure(a);
    const cv::Mat view(int(a.shape(0)), int(a.shape(1)), CV_16UC1, const_cast<uint16_t*>(c.data()));
    cv::Mat d;
    view.convertTo(d, CV_32F, 1.0 / depth_scale);
    return d;
  }
  if (py::isinstance<py::array_t<float>>(a)) {
    const auto c = py::array_t<float, py::array::c_style>::ensure(a);
    return cv::Mat(int(a.shape(0)), int(a.shape(1)), CV_32FC1, const_cast<float*>(c.data())).clone();
  }
  throw py::type_error(fn + "(): depth must be uint16 (with depth_scale) or float32 metres, got " +
                       std::string(py::str(a.dtype())));
}

// ---------------------------------------------------------------------------------------------
// Calibration.

/// A calibration argument: a Camera (read_calibration) or a calibration file (.yaml terramap,
/// .txt KITTI object), checked against the image's size.
CameraModel cameraArg(const py::object& calib, int width, int height, const std::string& fn) {
  CameraModel cam;
  std::string what = "the calibration";
  if (py::isinstance<CameraModel>(calib)) {
    cam = calib.cast<CameraModel>();
  } else {
    const std::string path = pathArg(calib, fn, "calib");
    cam = io::readCalibrationFile(path, width, height);
    what = path;
  }
  if (cam.width != width || cam.height != height)
    throw py::value_error(fn + "(): the image is " + std::to_string(width) + "x" + std::to_string(height) + ", " + what +
                          " says " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  return cam;
}

py::array_t<double> matrixOf(const Eigen::Matrix4d& M) {
  py::array_t<double> a({4, 4});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.mutable_data()) = M;
  return a;
}

// ---------------------------------------------------------------------------------------------
// selfsup

py::dict trainingPixels(const std::vector<TrainingPixel>& px) {
  py::array_t<int32_t> u(py::ssize_t(px.size())), v(py::ssize_t(px.size())), point(py::ssize_t(px.size()));
  py::array_t<int8_t> label(py::ssize_t(px.size()));
  py::array_t<float> depth(py::ssize_t(px.size()));
  for (size_t i = 0; i < px.size(); ++i) {
    u.mutable_data()[i] = px[i].u, v.mutable_data()[i] = px[i].v, point.mutable_data()[i] = px[i].point;
    label.mutable_data()[i] = px[i].label, depth.mutable_data()[i] = px[i].depth;
  }
  py::dict d;
  d["u"] = u, d["v"] = v, d["label"] = label, d["depth"] = depth, d["point"] = point;
  return d;
}

py::list featureNames(const std::vector<int>& selected) {
  py::list l;
  for (int f : selected) l.append(visualFeatureNames()[size_t(f)]);
  return l;
}

/// VisualModel.classify: classifyImage, the mask as `terramap visual-classify` writes it.
py::array classifyWith(const VisualModel& model, const py::array& image, bool exact, bool refine) {
  const cv::Mat bgr = bgrFromArray(image, "classify", "image");
  ImageClassifyParams p;
  if (exact) p.dense.mode = DenseClassifierParams::Mode::kExact;
  p.refine = refine;
  cv::Mat mask;
  {
    py::gil_scoped_release release;
    classifyImage(model, bgr, p, mask);
  }
  return arrayOf(mask);
}

// ---------------------------------------------------------------------------------------------
// online

/// Keyword arguments of `table` (those it has) apart from the rest.
template <class P>
std::pair<py::kwargs, py::kwargs> splitKwargs(const py::kwargs& kw, const Settings<P>& table) {
  py::kwargs in, rest;
  for (const auto& item : kw) (findSetting(table, std::string(py::str(item.first))) ? in : rest)[item.first] = item.second;
  return {in, rest};
}

py::dict stepRecord(const OnlineStepResult& r) {
  py::dict d;
  d["frame"] = r.frame, d["status"] = std::string(toString(r.status)), d["message"] = r.message;
  d["lidar_trained"] = r.lidar_trained, d["retrained"] = r.retrained, d["rejected"] = r.rejected;
  d["lidar_agreement"] = r.lidar_agreement, d["lidar_pixels"] = r.lidar_pixels, d["trigger"] = r.trigger;
  d["eafp"] = r.eval.eafp, d["eafn"] = r.eval.eafn, d["eaf"] = r.eval.eaf;
  d["t_afp"] = r.t_afp, d["t_afn"] = r.t_afn, d["t_af"] = r.t_af;
  d["added"] = r.update.added, d["removed"] = r.update.removed;
  d["training_size"] = r.training_size, d["support_vectors"] = r.support_vectors;
  d["ground_share"] = r.mask.empty() ? std::nan("") : double(cv::countNonZero(r.mask)) / double(r.mask.total());
  py::dict t;
  t["features"] = r.features_ms, t["classify"] = r.classify_ms, t["eval"] = r.eval_ms, t["retrain"] = r.retrain_ms;
  t["fixed"] = r.fixed_ms, t["lidar_ground"] = r.lidar_ground_ms, t["lidar_labels"] = r.lidar_labels_ms;
  t["lidar_paint"] = r.lidar_paint_ms, t["total"] = r.total_ms;
  d["timings"] = t;
  d["mask"] = arrayOf(r.mask), d["mask_raw"] = arrayOf(r.mask_raw), d["decision"] = arrayOf(r.decision);
  if (!r.fixed_mask.empty()) d["fixed_mask"] = arrayOf(r.fixed_mask);
  return d;
}

class PyOnlineLearner {
 public:
  PyOnlineLearner(GroundModel model, OnlineParams params) : model_(std::move(model)), params_(std::move(params)) {}

  py::dict step(const py::array& image, const py::object& points, const py::object& calib) {
    const cv::Mat bgr = bgrFromArray(image, "step", "image");
    std::unique_ptr<CameraModel> cam;
    if (!calib.is_none()) cam = std::make_unique<CameraModel>(cameraArg(calib, bgr.cols, bgr.rows, "step"));
    if (!learner_) {
      if (!cam) throw py::value_error("step(): the first frame needs calib (a calibration file or a Camera)");
      learner_ = std::make_unique<OnlineLearner>(model_, *cam, params_);
    }
    const bool with_scan = !points.is_none();
    if (with_scan) scanFromArray(points.cast<py::array>(), "step", scan_);
    OnlineStepResult r;
    {
      py::gil_scoped_release release;
      r = learner_->step(bgr, with_scan ? &scan_ : nullptr, cam.get());
    }
    return stepRecord(r);
  }
  bool wantsScan() const { return !learner_ || learner_->wantsScan(); }
  const OnlineLearner* learner() const { return learner_.get(); }
  const OnlineParams& params() const { return params_; }

 private:
  GroundModel model_;
  OnlineParams params_;
  std::unique_ptr<OnlineLearner> learner_;
  Scan scan_;
};

// ---------------------------------------------------------------------------------------------
// RGB-D odometry

PinholeIntrinsics intrinsicsArg(const py::handle& h, const std::string& fn = "RgbdOdometry") {
  const std::string usage = fn + "(): intrinsics must be (fx, fy, cx, cy, width, height) or a dict of those";
  const auto number = [&](py::handle v, const std::string& name) {
    if (!isReal(v)) throw py::type_error(fn + "(): intrinsics " + name + " must be a number, got " + typeName(v));
    return py::cast<double>(v);
  };
  const auto whole = [&](double v, const std::string& name) {
    if (!(std::abs(v) < 1e9) || double(int(v)) != v)
      throw py::value_error(fn + "(): intrinsics " + name + " must be a whole number, got " + setting::numberText(v));
    return int(v);
  };
  PinholeIntrinsics k;
  if (py::isinstance<py::dict>(h)) {
    for (const auto& item : py::reinterpret_borrow<py::dict>(h)) {
      const std::string key = py::str(item.first);
      if (key == "fx") k.fx = number(item.second, key);
      else if (key == "fy") k.fy = number(item.second, key);
      else if (key == "cx") k.cx = number(item.second, key);
      else if (key == "cy") k.cy = number(item.second, key);
      else if (key == "width") k.width = whole(number(item.second, key), key);
      else if (key == "height") k.height = whole(number(item.second, key), key);
      else throw py::value_error(fn + "(): intrinsics has no key '" + key + "' (fx, fy, cx, cy, width, height)");
    }
  } else {
    if (PyUnicode_Check(h.ptr()) || !PySequence_Check(h.ptr())) throw py::type_error(usage + ", got " + typeName(h));
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(h);
    if (seq.size() != 6) throw py::value_error(usage);
    const char* names[6] = {"fx", "fy", "cx", "cy", "width", "height"};
    double v[6];
    for (size_t i = 0; i < 6; ++i) v[i] = number(seq[i], names[i]);
    k.fx = v[0], k.fy = v[1], k.cx = v[2], k.cy = v[3], k.width = whole(v[4], "width"), k.height = whole(v[5], "height");
  }
  try {
    k.validate();
  } catch (const Error& e) {
    throw py::value_error(fn + "(): " + e.what());
  }
  return k;
}

/// A timestamp argument: a finite number (s).
double stampArg(const py::handle& t) {
  if (!isReal(t)) throw py::type_error("step(): timestamp must be a number (s), got " + typeName(t));
  const double v = py::cast<double>(t);
  if (!std::isfinite(v)) throw py::value_error("step(): timestamp must be finite, got " + setting::numberText(v));
  return v;
}

/// step()'s colour and depth as the library takes them, both of the intrinsics' size.
std::pair<cv::Mat, cv::Mat> rgbdFrame(const py::array& color, const py::array& depth, double depth_scale,
                                      const PinholeIntrinsics& k) {
  cv::Mat bgr = bgrFromArray(color, "step", "color");
  cv::Mat d = depthFromArray(depth, depth_scale, "step");
  if (bgr.cols != k.width || bgr.rows != k.height || d.cols != k.width || d.rows != k.height)
    throw py::value_error("step(): color is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", depth " +
                          std::to_string(d.cols) + "x" + std::to_string(d.rows) + ", the intrinsics " +
                          std::to_string(k.width) + "x" + std::to_string(k.height));
  return {bgr, d};
}

/// What RgbdOdometry.step and RgbdMapper.step return of the odometry.
py::dict odometryRecord(const RgbdOdometryResult& r) {
  py::dict out;
  out["status"] = std::string(toString(r.status)), out["message"] = r.message;
  out["tracking"] = std::string(toString(r.tracking));
  out["pose"] = matrixOf(r.T_world_cam.matrix()), out["motion"] = matrixOf(r.T_prev_cur.matrix());
  out["features"] = r.features, out["matches"] = r.matches, out["ransac_inliers"] = r.ransac_inliers;
  out["icp_iterations"] = r.icp_iterations, out["dense_points"] = r.dense_points;
  out["feature_rms_m"] = r.feature_rms_m, out["dense_rms_m"] = r.dense_rms_m, out["overlap"] = r.overlap;
  out["converged"] = r.converged, out["keyframe"] = r.keyframe;
  py::dict t;
  t["features"] = r.features_ms, t["ransac"] = r.ransac_ms, t["icp"] = r.icp_ms, t["total"] = r.total_ms;
  out["timings"] = t;
  return out;
}

class PyRgbdOdometry {
 public:
  PyRgbdOdometry(const PinholeIntrinsics& k, const RgbdOdometryParams& p) : k_(k), odo_(k, p) {}

  py::dict step(const py::array& color, const py::array& depth, const py::object& timestamp, double depth_scale) {
    const auto [bgr, d] = rgbdFrame(color, depth, depth_scale, k_);
    const double stamp = timestamp.is_none() ? double(frames_) : stampArg(timestamp);  // checked before the step
    RgbdOdometryResult r;
    {
      py::gil_scoped_release release;
      r = odo_.step(bgr, d);
    }
    py::dict out = odometryRecord(r);
    out["stamp"] = stamp;
    ++frames_;
    return out;
  }
  void reset() {
    odo_.reset();
    frames_ = 0;
  }
  const RgbdOdometryParams& params() const { return odo_.params(); }

 private:
  PinholeIntrinsics k_;
  RgbdOdometry odo_;
  size_t frames_ = 0;
};

// ---------------------------------------------------------------------------------------------
// RGB-D semantic mapping

class PyRgbdMapper {
 public:
  PyRgbdMapper(const PinholeIntrinsics& k, const RgbdMapperParams& p, std::unique_ptr<TerrainClassifier> terrain)
      : k_(k), mapper_(k, p, std::move(terrain)) {}

  py::dict step(const py::array& color, const py::array& depth, const py::object& timestamp, double depth_scale) {
    const auto [bgr, d] = rgbdFrame(color, depth, depth_scale, k_);
    const double stamp = timestamp.is_none() ? double(mapper_.trajectory().size()) : stampArg(timestamp);
    RgbdMapperFrame f;
    {
      py::gil_scoped_release release;
      f = mapper_.step(bgr, d, stamp);
    }
    py::dict out = odometryRecord(f.odometry);
    out["index"] = f.index, out["stamp"] = f.stamp;
    out["labelled"] = f.labelled, out["fused"] = f.fused;
    out["ground_plane"] = f.labelled && f.plane.status == Status::kOk;
    py::dict t = out["timings"];
    t["odometry"] = f.odometry.total_ms, t["label"] = f.label_ms, t["terrain"] = f.terrain_ms, t["fuse"] = f.fuse_ms;
    return out;
  }

  /// The map as arrays: points (M, 3) float32 (world, m), colors (M, 3) uint8 RGB, labels (M,)
  /// uint8 (0 background, 1 sidewalk, 2 road, 3 obstacle, 4 ground, 255 unknown), observations.
  py::dict mapArrays() const {
    const std::vector<MapPoint> pts = mapper_.map().points();
    const auto n = py::ssize_t(pts.size());
    py::array_t<float> xyz({n, py::ssize_t(3)});
    py::array_t<uint8_t> rgb({n, py::ssize_t(3)}), label(n);
    py::array_t<uint32_t> obs(n);
    float* x = xyz.mutable_data();
    uint8_t* c = rgb.mutable_data();
    for (size_t i = 0; i < pts.size(); ++i) {
      const MapPoint& p = pts[i];
      x[3 * i] = p.x, x[3 * i + 1] = p.y, x[3 * i + 2] = p.z;
      c[3 * i] = p.r, c[3 * i + 1] = p.g, c[3 * i + 2] = p.b;
      label.mutable_data()[i] = p.label, obs.mutable_data()[i] = p.observations;
    }
    py::dict d;
    d["points"] = xyz, d["colors"] = rgb, d["labels"] = label, d["observations"] = obs;
    return d;
  }

  /// (N, 8) TUM rows (stamp tx ty tz qx qy qz qw), one a frame, as trajectory.txt holds them.
  py::array_t<double> trajectory() const {
    const auto& poses = mapper_.trajectory();
    py::array_t<double> a({py::ssize_t(poses.size()), py::ssize_t(8)});
    double* d = a.mutable_data();
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Quaterniond q(poses[i].T_world_cam.linear());
      const Eigen::Vector3d t = poses[i].T_world_cam.translation();
      const double row[8] = {poses[i].stamp, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
      std::memcpy(d + 8 * i, row, sizeof row);
    }
    return a;
  }
  const RgbdMapperParams& params() const { return mapper_.params(); }

 private:
  PinholeIntrinsics k_;
  RgbdMapper mapper_;
};

// ---------------------------------------------------------------------------------------------
// Terrain by watching

std::string objectModelPath(const py::object& given, const std::string& module_dir, const std::string& fn) {
  if (given.is_none()) return (std::filesystem::path(dataDir(module_dir)) / "models" / "object.model").string();
  return pathArg(given, fn, "object_model");
}

class PyObserver {
 public:
  PyObserver(const ObserveParams& p, const ObjectModel& objects) : obs_(p, objects) {}

  py::dict feed(const py::array& frame) {
    const cv::Mat bgr = bgrFromArray(frame, "feed", "frame");
    if (!size_.empty() && bgr.size() != size_)
      throw py::value_error("feed(): the frame is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                            ", the first was " + std::to_string(size_.width) + "x" + std::to_string(size_.height));
    size_ = bgr.size();
    ObserveFrameResult r;
    {
      py::gil_scoped_release release;
      r = obs_.feed(bgr);
    }
    py::dict d;
    d["classified"] = r.classified;
    d["person"] = r.classes[0], d["vehicle"] = r.classes[1], d["other"] = r.classes[2];
    d["ms"] = r.total_ms;
    return d;
  }

  py::dict finish() {
    TerrainModel model;
    cv::Mat terrain;
    ObserveResult r;
    {
      py::gil_scoped_release release;
      r = obs_.finish(model, terrain);
    }
    py::dict d;
    d["status"] = std::string(toString(r.status)), d["message"] = r.message;
    d["frames"] = r.frames, d["objects"] = r.objects;
    d["humans"] = r.paths.humans, d["vehicles"] = r.paths.vehicles, d["noise"] = r.paths.noise;
    d["undecided"] = r.paths.undecided, d["two_class"] = r.two_class;
    d["terrain"] = arrayOf(terrain);  // 0 background, 1 sidewalk, 2 road
    d["sidewalk"] = arrayOf(r.paths.sidewalk), d["road"] = arrayOf(r.paths.road);
    d["background"] = arrayOf(obs_.background());
    d["terrain_model"] = model.serialize();
    return d;
  }

 private:
  Observer obs_;
  cv::Size size_;
};

/// simulate_forest / _street / _rgbd: the scene's settings from keyword arguments (validated), the
/// folder checked, then written as `terramap simulate SCENE` writes it.
template <class P, class W>
py::dict simulateScene(const char* fn, const Settings<P>& table, W write, int frames, const py::object& dir_arg, bool force,
                       const py::kwargs& kw) {
  P p;
  applyKwargs(table, p, kw, fn, true);
  if (frames < 1 || frames > kMaxSimFrames)
    throw py::value_error(std::string(fn) + "(): frames must be in 1.." + std::to_string(kMaxSimFrames) + ", got " +
                          std::to_string(frames));
  const std::string dir = checkSimFolder(pathArg(dir_arg, fn, "output_dir"), force);
  SimFolderResult r;
  {
    py::gil_scoped_release release;
    r = write(p, frames, dir);
  }
  py::dict d;
  d["output_dir"] = dir, d["frames"] = r.frames, d["points"] = r.points, d["objects"] = r.objects, d["ms"] = r.ms;
  return d;
}

}  // namespace

/// The frames of a bag (io::BagFrameSource) one at a time, as a dict each (read_bag_frames).
struct PyBagFrames {
  explicit PyBagFrames(std::unique_ptr<io::BagFrameSource> s) : source(std::move(s)) {}
  py::dict next() {
    io::Frame f;
    {
      py::gil_scoped_release release;
      if (!source->next(f)) {
        py::gil_scoped_acquire acquire;
        throw py::stop_iteration();
      }
    }
    py::dict d;
    d["index"] = f.index;
    d["name"] = f.name;
    d["stamp"] = f.stamp;
    d["image"] = arrayOf(f.image);
    d["scan"] = f.scan ? py::object(scanTuple(*f.scan)[0]) : py::object(py::none());
    d["depth"] = f.depth.empty() ? py::object(py::none()) : py::object(arrayOf(f.depth));
    return d;
  }
  std::unique_ptr<io::BagFrameSource> source;
};

PYBIND11_MODULE(_terramap_camera, m) {
  m.doc() = "terramap's camera pipelines (OpenCV), loaded by the terramap package on first use.";
  const py::module_ core = py::module_::import("terramap._terramap");
  translateErrors(core.attr("Error").ptr(), core.attr("FileError").ptr());
  // An OpenCV failure (a check inside cv::) is an Error too: its message, not OpenCV's source lines.
  static PyObject* const error = core.attr("Error").ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cv::Exception& e) {
      PyErr_SetString(error, ("OpenCV: " + e.err).c_str());
    }
  });
  const std::string module_dir = packageDir();

  py::class_<PyBagFrames, std::shared_ptr<PyBagFrames>>(m, "BagFrames", "The frames of a bag (read_bag_frames).")
      .def("__iter__", [](std::shared_ptr<PyBagFrames> r) { return r; })
      .def("__next__", &PyBagFrames::next)
      .def("__len__", [](const PyBagFrames& r) { return r.source->size(); }, "the images of the topic (at most max_frames)")
      .def_property_readonly("image_size", [](const PyBagFrames& r) {
        const io::ImageSize s = r.source->imageSize().value_or(io::ImageSize{});
        return py::make_tuple(s.width, s.height);
      }, "(width, height) of the first image")
      .def_property_readonly("intrinsics", [](const PyBagFrames& r) -> py::object {
        const std::optional<PinholeIntrinsics> k = r.source->intrinsics();
        if (!k) return py::none();
        return py::make_tuple(k->fx, k->fy, k->cx, k->cy);
      }, "(fx, fy, cx, cy) of the camera info topic, or None")
      .def_property_readonly("unpaired", [](const PyBagFrames& r) { return r.source->unpaired(); });
  m.def("read_bag_frames", [](const py::object& path, const std::string& image_topic, const std::string& scan_topic,
                              const std::string& depth_topic, const std::string& camera_info_topic, double max_dt,
                              double depth_scale, bool require_partner, size_t max_frames) {
          io::BagSourceOptions o;
          o.image_topic = image_topic;
          o.scan_topic = scan_topic;
          o.depth_topic = depth_topic;
          o.camera_info_topic = camera_info_topic;
          o.sync.max_dt = max_dt;
          o.depth_scale = depth_scale;
          o.require_partner = require_partner;
          o.max_frames = max_frames;
          if (!(depth_scale > 0)) throw Error("read_bag_frames(): depth_scale must be > 0");
          return std::make_shared<PyBagFrames>(std::make_unique<io::BagFrameSource>(pathArg(path, "read_bag_frames", "path"), o));
        },
        py::arg("path"), py::arg("image_topic"), py::arg("scan_topic") = "", py::arg("depth_topic") = "",
        py::arg("camera_info_topic") = "", py::arg("max_dt") = 0.05, py::arg("depth_scale") = 1000.0,
        py::arg("require_partner") = false, py::arg("max_frames") = 0,
        "The frames of a bag as the camera commands read them (online --bag, rgbd-map --bag): an iterator of\n"
        "dicts {index, name, stamp (s, the image's header stamp), image (H, W, 3) uint8 RGB, scan (N, 3|4) or None,\n"
        "depth (H, W) float32 metres or None}; each image paired with the nearest scan or depth image whose header\n"
        "stamp is within max_dt s, each used once (require_partner: images without one are skipped).");

  m.def("read_image", [](const py::object& path) { return arrayOf(io::readColorImage(pathArg(path, "read_image", "path"))); },
        py::arg("path"), "Reads a PNG or JPEG image as the commands do: an (H, W, 3) uint8 RGB array.");

  m.def("read_depth", [](const py::object& path) {
          const cv::Mat d = io::readDepthImage(pathArg(path, "read_depth", "path"));
          py::array_t<uint16_t> a({py::ssize_t(d.rows), py::ssize_t(d.cols)});
          for (int y = 0; y < d.rows; ++y) std::memcpy(a.mutable_data(y, 0), d.ptr<uint16_t>(y), size_t(d.cols) * 2);
          return a;
        },
        py::arg("path"), "Reads a 16-bit depth PNG unchanged: an (H, W) uint16 array (TUM: metres x 5000).");

  py::class_<CameraModel>(m, "Camera", "A LIDAR-to-camera calibration (read_calibration).")
      .def_readonly("width", &CameraModel::width)
      .def_readonly("height", &CameraModel::height)
      .def_readonly("fx", &CameraModel::fx)
      .def_readonly("fy", &CameraModel::fy)
      .def_readonly("cx", &CameraModel::cx)
      .def_readonly("cy", &CameraModel::cy)
      .def_property_readonly("T_cam_lidar", [](const CameraModel& c) {
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        T.topLeftCorner<3, 3>() = c.R_cam_lidar;
        T.topRightCorner<3, 1>() = c.t_cam_lidar;
        return matrixOf(T);
      }, "(4, 4): LIDAR points into the camera frame")
      .def("__repr__", [](const CameraModel& c) {
        return "<Camera " + std::to_string(c.width) + "x" + std::to_string(c.height) + ", fx " + setting::numberText(c.fx) + ">";
      });
  m.def("read_calibration", [](const py::object& path, int width, int height) {
          return io::readCalibrationFile(pathArg(path, "read_calibration", "path"), width, height);
        },
        py::arg("path"), py::arg("width") = 0, py::arg("height") = 0,
        "Reads a calibration as the camera commands do: terramap .yaml / .yml, or a KITTI object .txt (whose\n"
        "image size width x height must be given).");

  py::class_<VisualModel>(m, "VisualModel", "A visual ground classifier (selfsup's visual.model).")
      .def_static("load", [](const py::object& path) {
                    return readModelFile<VisualModel>(pathArg(path, "VisualModel.load", "path"));
                  }, py::arg("path"), "Reads a visual.model file.")
      .def("save", [](const VisualModel& v, const py::object& path) { io::writeTextFile(pathArg(path, "save", "path"), v.serialize()); },
           py::arg("path"), "Writes the model as selfsup's visual.model.")
      .def("classify", &classifyWith, py::arg("image"), py::arg("exact") = false, py::arg("refine") = true,
           "Ground mask of an image, as `terramap visual-classify` writes it: (H, W) uint8, 255 ground. exact:\n"
           "every pixel's SVM decision (slow) instead of the interpolation table; refine: the largest ground\n"
           "region kept and its holes filled (sec. 7.1.1).")
      .def_property_readonly("selected", [](const VisualModel& v) { return featureNames(v.selected); },
                             "the features AdaBoost selected, in the SVM's column order")
      .def_property_readonly("C", [](const VisualModel& v) { return v.svm.params().C; })
      .def_property_readonly("gamma", [](const VisualModel& v) { return v.svm.params().gamma; })
      .def_property_readonly("support_vectors", [](const VisualModel& v) { return v.svm.supportVectors().size(); });

  using SelfSupPtr = std::shared_ptr<SelfSupResult>;
  py::class_<SelfSupResult, SelfSupPtr>(m, "SelfSupResult", "What the self-supervised chain made of one scan and image.")
      .def_property_readonly("status", [](const SelfSupResult& r) { return std::string(toString(r.status)); })
      .def_property_readonly("message", [](const SelfSupResult& r) { return r.message; })
      .def_property_readonly("mask", [](const SelfSupResult& r) { return arrayOf(r.mask); },
                             "(H, W) uint8: 255 ground (refined), as selfsup's mask.png")
      .def_property_readonly("mask_raw", [](const SelfSupResult& r) { return arrayOf(r.mask_raw); },
                             "(H, W) uint8: the classifier's own per-pixel mask")
      .def_property_readonly("decision", [](const SelfSupResult& r) { return arrayOf(r.decision); },
                             "(H, W) float32: the SVM decision (> 0 ground)")
      .def_property_readonly("training", [](const SelfSupResult& r) { return trainingPixels(r.training.pixels); },
                             "the training pixels as training.csv holds them: u, v, label (+1 ground, -1 non-ground),\n"
                             "depth (m), point (index into the scan), each an (M,) array")
      .def_property_readonly("model", [](const SelfSupResult& r) { return r.model; }, "the VisualModel trained")
      .def_property_readonly("selected", [](const SelfSupResult& r) { return featureNames(r.model.selected); })
      .def_property_readonly("C", [](const SelfSupResult& r) { return r.visual.C; })
      .def_property_readonly("gamma", [](const SelfSupResult& r) { return r.visual.gamma; })
      .def_property_readonly("cv_accuracy", [](const SelfSupResult& r) { return r.visual.cv_accuracy; })
      .def_property_readonly("counts", [](const SelfSupResult& r) {
        py::dict d;
        d["training_pixels"] = r.training.pixels.size(), d["ground_pixels"] = r.training.ground;
        d["non_ground_pixels"] = r.training.non_ground, d["in_view"] = r.training.in_view;
        d["occluded"] = r.training.occluded, d["uncertain"] = r.training.uncertain, d["impure"] = r.training.impure;
        d["support_vectors"] = r.visual.support_vectors, d["exact_pixels"] = r.dense.exact_pixels;
        d["lidar_ground"] = r.ground.ground, d["lidar_non_ground"] = r.ground.non_ground;
        return d;
      })
      .def_property_readonly("timings", [](const SelfSupResult& r) {
        py::dict d;
        d["ground"] = r.ground.total_ms, d["training_set"] = r.training.ms, d["features"] = r.visual.features_ms;
        d["selection"] = r.visual.selection_ms, d["cv"] = r.visual.cv_ms, d["svm_train"] = r.visual.train_ms;
        d["table"] = r.table_ms, d["classify"] = r.dense.total_ms, d["refine"] = r.refine.ms, d["total"] = r.total_ms;
        return d;
      }, "milliseconds of each stage and in all")
      .def_property_readonly("settings", [](const SelfSupResult& r) { return settingsOf(selfSupSettings(), r.used); },
                             "the chain's settings as used (after scaling to the image)")
      .def("__repr__", [](const SelfSupResult& r) {
        return "<SelfSupResult " + std::string(toString(r.status)) + ": " + std::to_string(r.training.pixels.size()) +
               " training pixels>";
      });

  const std::string ss_kw = kwargsDoc(selfSupSettings(), true);
  m.def("selfsup", [module_dir](const py::array& points, const py::array& image, const py::object& calib,
                                const py::object& model, const py::kwargs& kw) {
          SelfSupParams p;
          applyKwargs(selfSupSettings(), p, kw, "selfsup", true);
          const GroundModel gm = loadModel(pathArg(model, "selfsup", "model"), module_dir);
          Scan scan;
          scanFromArray(points, "selfsup", scan);
          const cv::Mat bgr = bgrFromArray(image, "selfsup", "image");
          const CameraModel cam = cameraArg(calib, bgr.cols, bgr.rows, "selfsup");
          auto r = std::make_shared<SelfSupResult>();
          {
            py::gil_scoped_release release;
            *r = runSelfSupervised(scan, gm, cam, bgr, p);
          }
          return r;
        },
        py::arg("points"), py::arg("image"), py::arg("calib"), py::arg("model") = "vehicle",
        ("The self-supervised chain of `terramap selfsup` (Zhou et al. 2012 sec. 6) on one scan and its image:\n"
         "points (N, 3|4) float32/float64, image (H, W, 3) uint8 RGB, calib a calibration file or a Camera,\n"
         "model the ground model. Returns a SelfSupResult (status 'failed' with a message when the data\n"
         "cannot train a classifier).\n\nKeyword arguments (the flags of `terramap selfsup`, with '_'):\n" + ss_kw).c_str());

  py::class_<PyOnlineLearner>(m, "OnlineLearner",
                              ("Online learning along a traverse (Zhou et al. 2012 sec. 7), as `terramap online` runs it.\n\n"
                               "OnlineLearner(model='vehicle', **settings): model the ground model; settings the flags of\n"
                               "`terramap online` (with '_'):\n" + kwargsDoc(onlineSettings(), true) +
                               "and of the self-supervised chain:\n" + ss_kw).c_str())
      .def(py::init([module_dir](const py::object& model, const py::kwargs& kw) {
             OnlineParams p;
             auto [own, rest] = splitKwargs(kw, onlineSettings());
             applyKwargs(onlineSettings(), p, own, "OnlineLearner", true);
             applyKwargs(selfSupSettings(), p.selfsup, rest, "OnlineLearner", true);
             return PyOnlineLearner(loadModel(pathArg(model, "OnlineLearner", "model"), module_dir), p);
           }),
           py::arg("model") = "vehicle")
      .def("step", &PyOnlineLearner::step, py::arg("image"), py::arg("points") = py::none(), py::arg("calib") = py::none(),
           "One frame: image (H, W, 3) uint8 RGB, points the scan of the same moment (used when wants_scan),\n"
           "calib a calibration file or Camera (needed on the first frame). Returns the frame's record as\n"
           "frames.csv holds it (those columns that need no truth), its timings, and mask, mask_raw and\n"
           "decision arrays.")
      .def_property_readonly("wants_scan", &PyOnlineLearner::wantsScan,
                             "whether the next step uses a scan (the first frame, and every lidar_every frames)")
      .def_property_readonly("frames", [](const PyOnlineLearner& o) { return o.learner() ? o.learner()->frames() : 0; })
      .def_property_readonly("retrainings", [](const PyOnlineLearner& o) { return o.learner() ? o.learner()->retrainings() : 0; })
      .def_property_readonly("model", [](const PyOnlineLearner& o) -> py::object {
        if (!o.learner() || !o.learner()->trained()) return py::none();
        return py::cast(o.learner()->model());
      }, "the VisualModel in force (None before the first frame)")
      .def_property_readonly("settings", [](const PyOnlineLearner& o) { return settingsOf(onlineSettings(), o.params()); });

  py::class_<PyRgbdOdometry>(m, "RgbdOdometry",
                             ("RGB-D visual odometry (Yi et al. 2014 Algorithm 3: Harris / ORB features, RANSAC, then\n"
                              "point-to-plane ICP), as `terramap rgbd-map` runs it.\n\n"
                              "RgbdOdometry(intrinsics, **settings): intrinsics (fx, fy, cx, cy, width, height) or a dict\n"
                              "of those; settings the odometry flags of `terramap rgbd-map` (with '_'):\n" +
                              kwargsDoc(RgbdOdometryParams::settings(), true)).c_str())
      .def(py::init([](const py::object& intrinsics, const py::kwargs& kw) {
             RgbdOdometryParams p;
             applyKwargs(RgbdOdometryParams::settings(), p, kw, "RgbdOdometry", true);
             return std::make_unique<PyRgbdOdometry>(intrinsicsArg(intrinsics), p);
           }),
           py::arg("intrinsics"))
      .def("step", &PyRgbdOdometry::step, py::arg("color"), py::arg("depth"), py::arg("timestamp") = py::none(),
           py::arg("depth_scale") = 5000.0,
           "One frame: color (H, W, 3) uint8 RGB or (H, W) grey, depth (H, W) uint16 (depth_scale units a metre,\n"
           "TUM 5000) or float32 metres. Returns pose (4, 4) camera-to-world, motion (4, 4) from the previous\n"
           "frame, tracking ('first', 'ok', 'motion model'), status, counts and timings.")
      .def("reset", &PyRgbdOdometry::reset, "Forgets the trajectory: the next frame is a first frame.")
      .def_property_readonly("settings", [](const PyRgbdOdometry& o) { return settingsOf(RgbdOdometryParams::settings(), o.params()); });

  py::class_<PyRgbdMapper>(m, "RgbdMapper",
                           ("The RGB-D semantic mapping of `terramap rgbd-map` (Yi et al. 2014 sec. 4-5): odometry, the\n"
                            "V-disparity ground plane of each frame, terrain classes with a terrain model, the frames fused\n"
                            "into a voxel map.\n\nRgbdMapper(intrinsics, terrain_model=None, **settings): intrinsics as\n"
                            "RgbdOdometry's; terrain_model a terrain-train model file (None: ground vs obstacle); settings the\n"
                            "flags of `terramap rgbd-map` (with '_'):\n" + kwargsDoc(rgbdMapperSettings(), true) +
                            "and the odometry's (RgbdOdometry).").c_str())
      .def(py::init([](const py::object& intrinsics, const py::object& terrain_model, const py::kwargs& kw) {
             RgbdMapperParams p;
             auto [own, rest] = splitKwargs(kw, rgbdMapperSettings());
             applyKwargs(RgbdOdometryParams::settings(), p.odometry, rest, "RgbdMapper", true);
             applyKwargs(rgbdMapperSettings(), p, own, "RgbdMapper", true);
             std::unique_ptr<TerrainClassifier> terrain;
             if (!terrain_model.is_none())
               terrain = std::make_unique<TerrainClassifier>(readModelFile<TerrainModel>(pathArg(terrain_model, "RgbdMapper", "terrain_model")));
             return std::make_unique<PyRgbdMapper>(intrinsicsArg(intrinsics, "RgbdMapper"), p, std::move(terrain));
           }),
           py::arg("intrinsics"), py::arg("terrain_model") = py::none())
      .def("step", &PyRgbdMapper::step, py::arg("color"), py::arg("depth"), py::arg("timestamp") = py::none(),
           py::arg("depth_scale") = 5000.0,
           "One frame, as RgbdOdometry.step takes it. Returns RgbdOdometry.step's record (pose, tracking, ...),\n"
           "whether the frame was labelled (ground plane, terrain) and fused into the map, and the timings of each.")
      .def("map_arrays", &PyRgbdMapper::mapArrays,
           "The map so far: points (M, 3) float32 (world, m), colors (M, 3) uint8 RGB, labels (M,) uint8\n"
           "(0 background, 1 sidewalk, 2 road, 3 obstacle, 4 ground, 255 unknown), observations (M,) uint32.")
      .def_property_readonly("trajectory", &PyRgbdMapper::trajectory,
                             "(N, 8) TUM rows (stamp tx ty tz qx qy qz qw, camera to world), as trajectory.txt")
      .def_property_readonly("settings", [](const PyRgbdMapper& o) { return settingsOf(rgbdMapperSettings(), o.params()); });

  m.def("simulate_forest", [](int frames, const py::object& output_dir, bool force, const py::kwargs& kw) {
          return simulateScene("simulate_forest", sim::forestSettings(), writeForestFolder, frames, output_dir, force, kw);
        },
        py::arg("frames"), py::arg("output_dir"), py::arg("force") = false,
        ("Writes a simulated forest traverse as `terramap simulate forest` does (KITTI-like: velodyne/, labels/,\n"
         "image_2/, gt_2/, calib.yaml, poses.txt, params.yaml; the same settings give the same bytes). An existing\n"
         "non-empty output_dir needs force=True (it is replaced). Returns output_dir, frames, points, ms.\n\n"
         "Keyword arguments (seed, lidar, undergrowth are `terramap simulate` flags):\n" +
         kwargsDoc(sim::forestSettings(), true)).c_str());
  m.def("simulate_street", [](int frames, const py::object& output_dir, bool force, const py::kwargs& kw) {
          return simulateScene("simulate_street", sim::streetSettings(), writeStreetFolder, frames, output_dir, force, kw);
        },
        py::arg("frames"), py::arg("output_dir"), py::arg("force") = false,
        ("Writes a simulated still-camera street as `terramap simulate street` does (frames/, terrain_gt.png,\n"
         "objects.txt, params.yaml).\n\nKeyword arguments:\n" + kwargsDoc(sim::streetSettings(), true)).c_str());
  m.def("simulate_rgbd", [](int frames, const py::object& output_dir, bool force, const py::kwargs& kw) {
          return simulateScene("simulate_rgbd", sim::rgbdSettings(), writeRgbdFolder, frames, output_dir, force, kw);
        },
        py::arg("frames"), py::arg("output_dir"), py::arg("force") = false,
        ("Writes a simulated RGB-D street drive as `terramap simulate rgbd` does (the TUM RGB-D layout).\n\n"
         "Keyword arguments:\n" + kwargsDoc(sim::rgbdSettings(), true)).c_str());

  py::class_<ObjectModel>(m, "ObjectClassifier", "The human / vehicle classifier of terrain by watching (object.model).")
      .def_static("load", [module_dir](const py::object& path) {
                    return readModelFile<ObjectModel>(objectModelPath(path, module_dir, "ObjectClassifier.load"));
                  }, py::arg("path") = py::none(), "Reads an object model file (None: the shipped object.model).")
      .def("classify", [](const ObjectModel& model, const py::array& crop, const py::object& mask) {
             const cv::Mat bgr = bgrFromArray(crop, "classify", "crop", 8);  // object-train's smallest crop
             cv::Mat m(bgr.size(), CV_8UC1, cv::Scalar(255));
             if (!mask.is_none()) {
               const py::array a = mask.cast<py::array>();
               if (!py::isinstance<py::array_t<uint8_t>>(a) || a.ndim() != 2 || a.shape(0) != bgr.rows || a.shape(1) != bgr.cols)
                 throw py::value_error("classify(): mask must be a uint8 array of the crop's (H, W)");
               const auto c = py::array_t<uint8_t, py::array::c_style>::ensure(a);
               cv::Mat(bgr.rows, bgr.cols, CV_8UC1, const_cast<uint8_t*>(c.data())).copyTo(m);
             }
             return std::string(objectClassName(classifyObject(model, bgr, m)));
           },
           py::arg("crop"), py::arg("mask") = py::none(),
           "'person', 'vehicle' or 'other' for an image crop (H, W, 3) uint8 RGB of one object; mask (H, W)\n"
           "uint8, non-zero on the object (default: all of the crop).");

  py::class_<PyObserver>(m, "Observer",
                         ("Terrain learned by watching (Yi et al. 2014), as `terramap observe` runs it: moving objects\n"
                          "detected, tracked and classified; their paths become sidewalk and road; a terrain SVM is\n"
                          "trained on them.\n\nObserver(object_model=None, **settings): the flags of `terramap observe`\n"
                          "(with '_'):\n" + kwargsDoc(observeSettings(), true)).c_str())
      .def(py::init([module_dir](const py::object& object_model, const py::kwargs& kw) {
             ObserveParams p;
             applyKwargs(observeSettings(), p, kw, "Observer", true);
             return std::make_unique<PyObserver>(p, readModelFile<ObjectModel>(objectModelPath(object_model, module_dir, "Observer")));
           }),
           py::arg("object_model") = py::none())
      .def("feed", &PyObserver::feed, py::arg("frame"),
           "One frame of the still camera: (H, W, 3) uint8 RGB. Returns the blobs classified on it.")
      .def("finish", &PyObserver::finish,
           "After the last frame: the paths, the terrain model and the terrain image. Returns a dict: status,\n"
           "message, frames, objects, humans, vehicles, noise, undecided, terrain (H, W) uint8 (0 background,\n"
           "1 sidewalk, 2 road), sidewalk and road (H, W) uint8 path masks, background (H, W, 3) RGB, and\n"
           "terrain_model (the model file's text).");
}
