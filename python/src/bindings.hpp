#pragma once
// What terramap's two Python extension modules share (_terramap, module.cpp; _terramap_camera,
// camera.cpp; the only translation units that include this and pybind11): keyword arguments from
// a settings table, path arguments, arrays, the errors and the data folder.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/error_context.hpp"
#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/model_path.hpp"
#include "terramap/pipeline/ground.hpp"

namespace py = pybind11;

namespace terramap::bindings {

// ---------------------------------------------------------------------------------------------
// Keyword arguments from a settings table.

inline std::string typeName(py::handle v) { return py::str(py::type::handle_of(v).attr("__name__")); }

inline bool isBool(py::handle v) { return PyBool_Check(v.ptr()) || py::type::handle_of(v).attr("__name__").cast<std::string>() == "bool_"; }
inline bool isInteger(py::handle v) { return !isBool(v) && PyIndex_Check(v.ptr()); }
inline bool isReal(py::handle v) { return !isBool(v) && (PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || PyNumber_Check(v.ptr())) && !PyUnicode_Check(v.ptr()); }

/// The Python value of setting `s`, typed as its description says; TypeError names the function,
/// the keyword and what it got.
inline SettingValue settingFromPython(const SettingInfo& s, py::handle v, const std::string& fn) {
  const auto wrong = [&](const char* want) {
    return py::type_error(fn + "(): " + s.key + " must be " + want + ", got " + typeName(v));
  };
  switch (s.type) {
    case SettingType::kBool:
      if (!isBool(v)) throw wrong("a bool");
      return PyObject_IsTrue(v.ptr()) == 1;
    case SettingType::kInt:
      if (!isInteger(v)) throw wrong("an int");
      return py::cast<int64_t>(v);
    case SettingType::kReal:
      if (!isReal(v)) throw wrong("a number");
      return py::cast<double>(v);
    case SettingType::kChoice:
      if (!PyUnicode_Check(v.ptr())) throw wrong(("one of the strings " + formatSetting(s, std::vector<std::string>(s.choices), 17, ',')).c_str());
      return v.cast<std::string>();
    case SettingType::kReals: {
      // A list, a tuple or a 1-D numpy array (a sequence too).
      if (PyUnicode_Check(v.ptr()) || !PySequence_Check(v.ptr())) throw wrong("a sequence of numbers");
      std::vector<double> r;
      for (py::handle x : py::reinterpret_borrow<py::sequence>(v)) {
        if (!isReal(x)) throw wrong("a sequence of numbers");
        r.push_back(py::cast<double>(x));
      }
      return r;
    }
    case SettingType::kNames: {
      if (PyUnicode_Check(v.ptr()) || !PySequence_Check(v.ptr())) throw wrong("a sequence of strings");
      std::vector<std::string> r;
      for (py::handle x : py::reinterpret_borrow<py::sequence>(v)) {
        if (!PyUnicode_Check(x.ptr())) throw wrong("a sequence of strings");
        r.push_back(x.cast<std::string>());
      }
      return r;
    }
  }
  throw wrong("?");
}

/// Applies keyword arguments to `p` through its table: an unknown keyword is a TypeError listing
/// the known ones, a value outside its range a ValueError; settings a trained model fixes
/// (`learned`) are refused unless `learned_ok`.
template <class P>
void applyKwargs(const Settings<P>& table, P& p, const py::kwargs& kw, const std::string& fn, bool learned_ok) {
  for (const auto& item : kw) {
    const std::string key = py::str(item.first);
    const Setting<P>* s = findSetting(table, key);
    if (!s) {
      std::string known;
      for (const auto& t : table)
        if (learned_ok || !t.learned) known += (known.empty() ? "" : ", ") + t.key;
      throw py::type_error(fn + "() got an unexpected keyword argument '" + key + "' (its settings: " + known + ")");
    }
    if (s->learned && !learned_ok)
      throw py::value_error(fn + "(): " + key + " is fixed by the model (it was trained with it); train a model to change it");
    const SettingValue v = settingFromPython(*s, item.second, fn);
    try {
      checkSetting(*s, v);
      s->set(p, v);
    } catch (const Error& e) {
      throw py::value_error(fn + "(): " + e.what());
    }
  }
  try {
    p.validate();
  } catch (const Error& e) {
    throw py::value_error(fn + "(): " + e.what());
  }
}

/// The keyword arguments a docstring lists: "name: help (unit, range)".
template <class P>
std::string kwargsDoc(const Settings<P>& table, bool learned_ok) {
  std::string d;
  for (const auto& s : table)
    if (learned_ok || !s.learned) d += "    " + s.key + ": " + s.describe() + "\n";
  return d;
}

/// A path argument: a str or any os.PathLike (pathlib.Path), as Python's own file functions take.
inline std::string pathArg(const py::object& o, const std::string& fn, const char* name) {
  if (PyUnicode_Check(o.ptr())) return o.cast<std::string>();
  py::object p;
  try {
    p = py::module_::import("os").attr("fspath")(o);
  } catch (const py::error_already_set&) {
    throw py::type_error(fn + "(): " + name + " must be a str or an os.PathLike, got " + typeName(o));
  }
  if (!PyUnicode_Check(p.ptr())) throw py::type_error(fn + "(): " + name + " must name a file as text, got bytes");
  return p.cast<std::string>();
}

// ---------------------------------------------------------------------------------------------
// Arrays and files.

template <class T>
py::array_t<T> toArray(const std::vector<T>& v) {
  py::array_t<T> a(py::ssize_t(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

/// The shipped model's folder: $TERRAMAP_DATA, else the install's share/terramap beside this
/// module (<prefix>/lib/python3*/dist-packages/terramap/ -> <prefix>/share/terramap), else the
/// source tree's data/ (a build-tree module).
inline std::string dataDir(const std::string& module_dir) {
  if (const char* e = std::getenv("TERRAMAP_DATA"); e && *e) return e;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path installed = (fs::path(module_dir) / "../../../../share/terramap").lexically_normal();
  if (!module_dir.empty() && fs::is_directory(installed / "models", ec)) return installed.string();
  return TERRAMAP_DEFAULT_DATA_DIR;
}

/// An (N, 3) or (N, 4) float32 / float64 array as a Scan (x y z [intensity]). float64 coordinates
/// are shifted as readScan() shifts a file's (UTM-sized values keep their centimetres in float32),
/// so that an array of a file's points gets the labels `terramap ground` gives the file.
inline void scanFromArray(const py::array& a, const std::string& fn, Scan& scan) {
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4))
    throw py::value_error(fn + "(): points must be an (N, 3) or (N, 4) array (x y z [intensity]), got shape " +
                          std::string(py::str(a.attr("shape"))));
  const bool f32 = py::isinstance<py::array_t<float>>(a), f64 = py::isinstance<py::array_t<double>>(a);
  if (!f32 && !f64)
    throw py::type_error(fn + "(): points must be float32 or float64, got " + std::string(py::str(a.dtype())));
  const size_t n = size_t(a.shape(0)), cols = size_t(a.shape(1));
  if (f64) {
    const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    scan = io::scanFromDoubles(c.data(), n, cols);  // shifted as readScan() shifts a file's points
    return;
  }
  // float32: into `scan`'s own storage, kept from the last call (no allocation in a loop).
  scan.points.resize(n);
  scan.origin.setZero();
  scan.rows = 1;
  scan.has_intensity = cols == 4;
  const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  const float* src = c.data();
  if (cols == 4) std::memcpy(static_cast<void*>(scan.points.data()), src, n * sizeof(Point));  // the same layout
  else
    for (size_t i = 0; i < n; ++i) scan.points[i] = Point{src[3 * i], src[3 * i + 1], src[3 * i + 2], 0.f};
}

/// A model file of type M (M::deserialize); an error is a FileError naming the file.
template <class M>
M readModelFile(const std::string& path) {
  return withContext(path, "", [&] { return M::deserialize(io::readTextFile(path)); });
}

/// A ground model by shipped name or path, as the CLI resolves it.
/// A scan as (points, fields): points (N, 3) or (N, 4) (x y z [intensity]), float32, or float64
/// world coordinates when the reader shifted them (a non-zero origin); fields names the columns.
inline py::tuple scanTuple(const Scan& s) {
  const size_t n = s.size(), cols = s.has_intensity ? 4 : 3;
  py::list fields;
  for (const char* f : {"x", "y", "z"}) fields.append(f);
  if (s.has_intensity) fields.append("intensity");
  const auto fill = [&](auto* d) {
    for (size_t i = 0; i < n; ++i) {
      const Point& p = s.points[i];
      d[cols * i] = p.x + s.origin.x(), d[cols * i + 1] = p.y + s.origin.y(), d[cols * i + 2] = p.z + s.origin.z();
      if (cols == 4) d[cols * i + 3] = p.intensity;
    }
  };
  if (s.origin.isZero()) {
    py::array_t<float> a({py::ssize_t(n), py::ssize_t(cols)});
    fill(a.mutable_data());
    return py::make_tuple(a, fields);
  }
  py::array_t<double> a({py::ssize_t(n), py::ssize_t(cols)});
  fill(a.mutable_data());
  return py::make_tuple(a, fields);
}

inline GroundModel loadModel(const std::string& model, const std::string& module_dir) {
  return readModelFile<GroundModel>(io::resolveModelPath(model, dataDir(module_dir)));
}

/// Every setting's value in `p`, by key (a Python dict).
template <class P>
py::dict settingsOf(const Settings<P>& table, const P& p) {
  py::dict d;
  for (const auto& s : table) std::visit([&](const auto& x) { d[py::str(s.key)] = py::cast(x); }, s.get(p));
  return d;
}

/// terramap::FileError raises `file_error` (an OSError), any other terramap::Error `error` (a
/// ValueError): the classes of _terramap, which _terramap_camera raises too.
inline void translateErrors(PyObject* error, PyObject* file_error) {
  static PyObject* const e = error;
  static PyObject* const f = file_error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& x) {
      PyErr_SetString(f, x.what());
    } catch (const Error& x) {
      PyErr_SetString(e, x.what());
    }
  });
}

/// The folder of the terramap package ("" when it cannot be found).
inline std::string packageDir() {
  try {
    const std::string f = py::module_::import("terramap").attr("__file__").cast<std::string>();
    return std::filesystem::path(f).parent_path().string();
  } catch (const py::error_already_set&) {
    return std::string();
  }
}

}  // namespace terramap::bindings
