// terramap's Python module (_terramap, imported by the terramap package): a thin layer over the
// library's Params / Result APIs, LIDAR and trajectories (no OpenCV: `import terramap` stays lean;
// the camera pipelines are _terramap_camera, camera.cpp, imported on first use). Keyword
// arguments are each Params' settings table (terramap/core/settings.hpp, through bindings.hpp):
// their names, types, ranges and help come from it, as the CLI's flags do.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/ros_messages.hpp"
#include "terramap/io/model_path.hpp"
#include "terramap/geometry/trajectory_metrics.hpp"
#include "terramap/pipeline/ground.hpp"
#include "bindings.hpp"

using namespace terramap;
using namespace terramap::bindings;

namespace {

// ---------------------------------------------------------------------------------------------
// Arrays.

// ---------------------------------------------------------------------------------------------
// ground

/// What GroundEstimator.estimate() returns: copies (the estimator reuses its buffers).
struct PyGroundResult {
  GroundResult r;
  py::array_t<uint8_t> labels;
  py::array_t<float> height;
};

PyGroundResult pyResult(const GroundResult& r) {
  PyGroundResult out;
  GroundResult& g = out.r;  // everything but the per-point vectors, which become the arrays
  g.status = r.status, g.message = r.message, g.points = r.points, g.invalid = r.invalid, g.columns = r.columns;
  g.seeds = r.seeds, g.seeds_dropped = r.seeds_dropped, g.ground = r.ground, g.non_ground = r.non_ground;
  g.unclassified = r.unclassified, g.outside_hull = r.outside_hull;
  g.grid_ms = r.grid_ms, g.features_ms = r.features_ms, g.classify_ms = r.classify_ms, g.seed_ms = r.seed_ms;
  g.tin_ms = r.tin_ms, g.label_ms = r.label_ms, g.total_ms = r.total_ms;
  out.labels = py::array_t<uint8_t>(py::ssize_t(r.labels.size()));
  uint8_t* l = out.labels.mutable_data();
  for (size_t i = 0; i < r.labels.size(); ++i) l[i] = uint8_t(r.labels[i]);
  out.height = toArray(r.height);
  return out;
}

class PyGroundEstimator {
 public:
  PyGroundEstimator(const std::string& model, const py::kwargs& kw, const std::string& module_dir,
                    const std::string& fn = "GroundEstimator")
      : est_([&] {
          GroundModel m = loadModel(model, module_dir);
          applyKwargs(GroundParams::settings(), m.params, kw, fn, false);
          return m;
        }()) {}

  PyGroundResult estimate(const py::array& points) {
    scanFromArray(points, "estimate", scan_);
    const GroundResult* r = nullptr;
    {
      py::gil_scoped_release release;
      r = &est_.run(scan_);
    }
    return pyResult(*r);
  }
  const GroundModel& model() const { return est_.model(); }

 private:
  GroundEstimator est_;
  Scan scan_;  ///< the points of the last call: its storage serves the next
};

// ---------------------------------------------------------------------------------------------
// traj_eval

/// Poses of a trajectory argument: an (N, 8) array of TUM rows (stamp tx ty tz qx qy qz qw,
/// camera-to-world) or an (N, 4, 4) array of camera-to-world matrices (stamps 0, 1, 2, ...).
std::vector<TrajectoryPose> posesFromArray(const py::handle& h, const char* name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a) throw py::type_error(std::string("traj_eval(): ") + name + " must be a numeric array");
  std::vector<TrajectoryPose> poses;
  const double* d = a.data();
  if (a.ndim() == 2 && a.shape(1) == 8) {
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      const double* r = d + 8 * i;
      Eigen::Quaterniond q(r[7], r[4], r[5], r[6]);
      if (!(q.norm() > 1e-9) || !std::isfinite(q.norm()))
        throw py::value_error(std::string("traj_eval(): ") + name + " row " + std::to_string(i) + ": the quaternion is not a rotation");
      TrajectoryPose p;
      p.stamp = r[0];
      p.T_world_cam.linear() = q.normalized().toRotationMatrix();
      p.T_world_cam.translation() = Eigen::Vector3d(r[1], r[2], r[3]);
      poses.push_back(p);
    }
  } else if (a.ndim() == 3 && a.shape(1) == 4 && a.shape(2) == 4) {
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      TrajectoryPose p;
      p.stamp = double(i);
      const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(d + 16 * i);
      p.T_world_cam.matrix() = M;
      poses.push_back(p);
    }
  } else {
    throw py::value_error(std::string("traj_eval(): ") + name + " must be (N, 8) TUM rows or (N, 4, 4) poses, got shape " +
                          std::string(py::str(a.attr("shape"))));
  }
  for (const auto& p : poses)
    if (!p.T_world_cam.matrix().allFinite() || !std::isfinite(p.stamp))
      throw py::value_error(std::string("traj_eval(): ") + name + " holds a value that is not finite");
  return poses;
}

py::dict trajEval(const py::handle& est_in, const py::handle& ref_in, int delta, const py::kwargs& kw) {
  TrajectoryMatchParams mp;
  applyKwargs(TrajectoryMatchParams::settings(), mp, kw, "traj_eval", true);
  if (delta < 1) throw py::value_error("traj_eval(): delta must be >= 1, got " + std::to_string(delta));
  const std::vector<TrajectoryPose> est = posesFromArray(est_in, "est"), ref = posesFromArray(ref_in, "ref");
  const auto pairs = matchByStamp(est, ref, mp);
  if (pairs.size() < 3)
    throw py::value_error("traj_eval(): only " + std::to_string(pairs.size()) + " of " + std::to_string(est.size()) +
                          " poses of est match a pose of ref (by stamp, max_dt " + setting::numberText(mp.max_dt) +
                          " s); at least 3 are needed");
  const AteResult ate = computeAte(est, ref, pairs);
  const RpeResult rpe = computeRpe(est, ref, pairs, delta);
  py::dict d, a, r;
  a["rmse_m"] = ate.rmse_m, a["mean_m"] = ate.mean_m, a["median_m"] = ate.median_m, a["max_m"] = ate.max_m;
  r["delta"] = delta, r["pairs"] = rpe.pairs, r["trans_rmse_m"] = rpe.trans_rmse_m, r["trans_mean_m"] = rpe.trans_mean_m;
  r["rot_rmse_deg"] = rpe.rot_rmse_deg, r["rot_mean_deg"] = rpe.rot_mean_deg;
  d["pairs"] = ate.pairs, d["ate"] = a, d["rpe"] = r, d["path_length_m"] = ate.path_length_m;
  py::array_t<double> T({4, 4});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(T.mutable_data()) = ate.T_ref_est.matrix();
  d["alignment_T_ref_est"] = T;
  return d;
}

}  // namespace

/// A bag held open for its summary (Bag).
struct PyBag {
  explicit PyBag(const std::string& path) : bag(io::openBag(path)) {}
  std::shared_ptr<io::Bag> bag;
};

/// Reads a bag's selected topics in time order (its own io::Bag: iterators do not share a cursor).
struct PyBagReader {
  PyBagReader(std::unique_ptr<io::Bag> b, const std::vector<std::string>& topics, bool as_scans)
      : bag(std::move(b)), scans(as_scans) {
    if (scans) io::requireTopic(*bag, topics.at(0), {"sensor_msgs/PointCloud2"}, "scans(topic)");
    bag->select(topics);
  }
  py::object next() {
    io::BagMessage m;
    Scan scan;
    uint64_t stamp = 0;
    {
      py::gil_scoped_release release;
      if (!bag->next(m)) {
        py::gil_scoped_acquire acquire;
        throw py::stop_iteration();
      }
      if (scans) {
        io::PointCloud2Info info;
        try {
          scan = io::decodePointCloud2(m.data.data(), m.data.size(), &info, m.encoding);
        } catch (const FileError&) {
          throw;
        } catch (const Error& e) {
          throw FileError(bag->path(), "topic " + m.topic + " message " + std::to_string(m.index) + ": " + e.what());
        }
        stamp = info.stamp_ns;
      }
    }
    if (!scans)
      return py::make_tuple(m.topic, m.index, m.stamp_ns, py::bytes(reinterpret_cast<const char*>(m.data.data()), m.data.size()));
    const py::tuple t = scanTuple(scan);
    return py::make_tuple(m.index, stamp, t[0], t[1]);
  }
  std::unique_ptr<io::Bag> bag;
  bool scans;
};

PYBIND11_MODULE(_terramap, m) {
  m.doc() = "terramap: self-supervised terrain learning from LIDAR, cameras and RGB-D (C++ core).";
  m.attr("__version__") = TERRAMAP_VERSION;
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  static py::exception<FileError> file_error(m, "FileError", PyExc_OSError);
  translateErrors(error.ptr(), file_error.ptr());
  const std::string module_dir = packageDir();

  py::class_<PyGroundResult>(m, "GroundResult", "Labels and counts of one scan (GroundEstimator.estimate, ground).")
      .def_readonly("labels", &PyGroundResult::labels, "(N,) uint8: 1 ground, 0 non-ground, 2 not classified")
      .def_readonly("height", &PyGroundResult::height, "(N,) float32: height above the TIN (m), NaN where none")
      .def_property_readonly("status", [](const PyGroundResult& r) { return std::string(toString(r.r.status)); },
                             "'ok', or 'failed' (message says why)")
      .def_property_readonly("message", [](const PyGroundResult& r) { return r.r.message; })
      .def_property_readonly("counts", [](const PyGroundResult& r) {
        const GroundResult& g = r.r;
        py::dict d;
        d["points"] = g.points, d["invalid"] = g.invalid, d["columns"] = g.columns, d["seeds"] = g.seeds;
        d["seeds_dropped"] = g.seeds_dropped, d["ground"] = g.ground, d["non_ground"] = g.non_ground;
        d["unclassified"] = g.unclassified, d["outside_hull"] = g.outside_hull;
        return d;
      }, "points, invalid, columns, seeds, seeds_dropped, ground, non_ground, unclassified, outside_hull")
      .def_property_readonly("timings", [](const PyGroundResult& r) {
        const GroundResult& g = r.r;
        py::dict d;
        d["grid"] = g.grid_ms, d["features"] = g.features_ms, d["classify"] = g.classify_ms, d["seeds"] = g.seed_ms;
        d["tin"] = g.tin_ms, d["label"] = g.label_ms, d["total"] = g.total_ms;
        return d;
      }, "milliseconds of each stage and in all")
      .def("__repr__", [](const PyGroundResult& r) {
        return "<GroundResult " + std::string(toString(r.r.status)) + ": " + std::to_string(r.r.points) + " points, " +
               std::to_string(r.r.ground) + " ground, " + std::to_string(r.r.non_ground) + " non-ground>";
      });

  const std::string kw = kwargsDoc(GroundParams::settings(), false);
  py::class_<PyGroundEstimator>(m, "GroundEstimator",
                                ("The LIDAR ground pipeline (Zhou et al. 2012 sec. 5, 6.1), set up once for many scans.\n\n"
                                 "GroundEstimator(model='vehicle', **settings): model is a shipped model's name (vehicle,\n"
                                 "airborne) or a model file; the settings override the model's (the flags of `terramap\n"
                                 "ground`, with '_'):\n" + kw).c_str())
      .def(py::init([module_dir](const py::object& model, const py::kwargs& kw) {
             return PyGroundEstimator(pathArg(model, "GroundEstimator", "model"), kw, module_dir);
           }),
           py::arg("model") = "vehicle")
      .def("estimate", &PyGroundEstimator::estimate, py::arg("points"),
           "Labels of one scan: points an (N, 3) or (N, 4) float32 / float64 array (x y z [intensity]).")
      .def_property_readonly("settings", [](const PyGroundEstimator& e) { return settingsOf(GroundParams::settings(), e.model().params); },
                             "every setting's value, as the model and the keyword arguments make it")
      .def_property_readonly("model_name", [](const PyGroundEstimator& e) { return e.model().name; });

  m.def("ground", [module_dir](const py::array& points, const py::object& model, const py::kwargs& kw) {
          PyGroundEstimator e(pathArg(model, "ground", "model"), kw, module_dir, "ground");
          return e.estimate(points);
        },
        py::arg("points"), py::arg("model") = "vehicle",
        ("Labels of one scan with a model: GroundEstimator(model, **settings).estimate(points).\n\n"
         "Keyword arguments (the flags of `terramap ground`, with '_'):\n" + kw).c_str());

  m.def("traj_eval", &trajEval, py::arg("est"), py::arg("ref"), py::arg("delta") = 1,
        ("Trajectory errors as `terramap traj-eval` (TUM RGB-D benchmark): the ATE after the rigid Horn /\n"
         "Umeyama alignment of est onto ref (no scale) and the RPE over poses `delta` apart. est and ref are\n"
         "(N, 8) arrays of TUM rows (stamp tx ty tz qx qy qz qw, camera-to-world) or (N, 4, 4) camera-to-world\n"
         "matrices (matched by index). Returns a dict: pairs, ate {rmse_m, mean_m, median_m, max_m}, rpe\n"
         "{delta, pairs, trans_rmse_m, trans_mean_m, rot_rmse_deg, rot_mean_deg}, path_length_m,\n"
         "alignment_T_ref_est (4, 4).\n\nKeyword arguments (the flags of `terramap traj-eval`):\n" +
         kwargsDoc(TrajectoryMatchParams::settings(), true)).c_str());

  m.def("data_dir", [module_dir] { return dataDir(module_dir); },
        "The folder the shipped models are read from: $TERRAMAP_DATA, else the install's share/terramap, else\n"
        "the source tree's data/ (a module in the build tree).");

  m.def("read_scan", [](const py::object& path_arg) { return scanTuple(io::readScan(pathArg(path_arg, "read_scan", "path"))); },
        py::arg("path"),
        "Reads a scan (KITTI .bin, PCD, PLY, LAS) as terramap ground does: (points, fields). points is (N, 3) or\n"
        "(N, 4) (x y z [intensity]), float32, or float64 when the file's coordinates are too large for float32\n"
        "(UTM: the reader had to shift them); fields names the columns.");

  py::class_<PyBag>(m, "Bag",
                    "A ROS 1 bag, a ROS 2 bag folder (sqlite3 or mcap storage) or an .mcap file, read without ROS\n"
                    "(terramap bag-info): Bag(path). Its summary (format, start_ns, end_ns, duration, message_count, topics)\n"
                    "and its messages in time order, one topic's at a time: scans(topic) yields (index, stamp_ns,\n"
                    "points, fields) for each sensor_msgs/PointCloud2 (points as read_scan gives them; stamp_ns the\n"
                    "header stamp); messages(topics) yields (topic, index, stamp_ns, data) with the serialized bytes\n"
                    "(stamp_ns the record's time). A bad bag or message raises terramap.FileError naming the bag,\n"
                    "the topic and the message's rank.")
      .def(py::init([](const py::object& path) { return PyBag(pathArg(path, "Bag", "path")); }), py::arg("path"))
      .def_property_readonly("path", [](const PyBag& b) { return b.bag->path(); })
      .def_property_readonly("format", [](const PyBag& b) { return b.bag->summary().format; })
      .def_property_readonly("start_ns", [](const PyBag& b) { return b.bag->summary().start_ns; })
      .def_property_readonly("end_ns", [](const PyBag& b) { return b.bag->summary().end_ns; })
      .def_property_readonly("duration", [](const PyBag& b) { return b.bag->summary().durationS(); }, "s")
      .def_property_readonly("message_count", [](const PyBag& b) { return b.bag->summary().messages; })
      .def_property_readonly("topics", [](const PyBag& b) {
        py::dict d;
        for (const io::BagConnection& c : b.bag->summary().connections)
          if (!d.contains(c.topic)) d[py::str(c.topic)] = py::make_tuple(c.type, b.bag->messageCount(c.topic));
        return d;
      }, "{topic: (type, message count)}")
      .def("scans", [](const PyBag& b, const std::string& topic) {
        auto it = std::make_shared<PyBagReader>(io::openBag(b.bag->path()), std::vector<std::string>{topic}, true);
        return it;
      }, py::arg("topic"), "An iterator over the sensor_msgs/PointCloud2 messages of `topic`: (index, stamp_ns, points, fields).")
      .def("messages", [](const PyBag& b, const std::vector<std::string>& topics) {
        return std::make_shared<PyBagReader>(io::openBag(b.bag->path()), topics, false);
      }, py::arg("topics") = std::vector<std::string>{},
         "An iterator over the messages of `topics` (every topic when empty): (topic, index, stamp_ns, data bytes).")
      .def("__repr__", [](const PyBag& b) {
        return "<terramap.Bag '" + b.bag->path() + "' " + b.bag->summary().format + ", " +
               std::to_string(b.bag->summary().messages) + " messages>";
      });
  py::class_<PyBagReader, std::shared_ptr<PyBagReader>>(m, "BagReader", "Messages of a Bag in time order (Bag.scans, Bag.messages).")
      .def("__iter__", [](std::shared_ptr<PyBagReader> r) { return r; })
      .def("__next__", &PyBagReader::next);

  m.def("write_labels", [](const py::object& path_arg, const py::array& labels) {
          const std::string path = pathArg(path_arg, "write_labels", "path");
          if (labels.ndim() != 1) throw py::value_error("write_labels(): labels must be an (N,) array");
          if (!py::isinstance<py::array_t<uint8_t>>(labels) && !py::isinstance<py::array_t<uint32_t>>(labels) &&
              !py::isinstance<py::array_t<int32_t>>(labels) && !py::isinstance<py::array_t<int64_t>>(labels) &&
              !py::isinstance<py::array_t<uint16_t>>(labels))
            throw py::type_error("write_labels(): labels must be an integer array, got " + std::string(py::str(labels.dtype())));
          const auto c = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(labels);
          std::vector<uint32_t> v(size_t(c.size()));
          for (size_t i = 0; i < v.size(); ++i) {
            const int64_t x = c.data()[i];
            if (x < 0 || x > 0xFFFFFFFFll) throw py::value_error("write_labels(): label " + std::to_string(x) + " at " + std::to_string(i) + " is not a uint32");
            v[i] = uint32_t(x);
          }
          io::writeLabelFile(path, v);
        },
        py::arg("path"), py::arg("labels"), "Writes a KITTI .label file (one uint32 a point), as terramap ground does.");
}
