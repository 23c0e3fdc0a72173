#pragma once
// Internal to the Python module: conversions shared by its translation units, the opaque
// containers, and the GIL-releasing, Ctrl-C-honouring wrapper of long calls.

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <pybind11/stl_bind.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"

// Edge weights stay one C++ vector on the Python side (no copy per call, no list of lists).
PYBIND11_MAKE_OPAQUE(std::vector<sightline::planning::MotionVisibility>)

namespace pybind11::detail {

/// Poses are 4x4 numpy arrays (homogeneous rigid transforms), as in Drake and spatialmath.
template <>
struct type_caster<Eigen::Isometry3d> {
  PYBIND11_TYPE_CASTER(Eigen::Isometry3d, const_name("numpy.ndarray[numpy.float64[4, 4]]"));

  bool load(handle src, bool convert) {
    type_caster<Eigen::Matrix4d> m;
    if (!m.load(src, convert)) return false;
    const Eigen::Matrix4d& M = m;
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if (!M.allFinite() || (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 0 ||
        (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        R.determinant() < 0) {
      throw sightline::InputError(
          "a pose must be a 4x4 rigid transform (rotation, translation, last row 0 0 0 1)");
    }
    value.matrix() = M;
    return true;
  }

  static handle cast(const Eigen::Isometry3d& X, return_value_policy /*policy*/,
                     handle /*parent*/) {
    return type_caster<Eigen::Matrix4d>::cast(Eigen::Matrix4d(X.matrix()),
                                              return_value_policy::move, handle());
  }
};

}  // namespace pybind11::detail

namespace sightline::python {

namespace py = pybind11;

/// float64 arrays, converted from anything array-like.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// (N, 3) or (3,) points; `what` names the argument in the InputError.
[[nodiscard]] std::vector<Eigen::Vector3d> to_points(const DoubleArray& a, std::string_view what);
/// An (N, 3) array.
[[nodiscard]] py::array_t<double> from_points(const std::vector<Eigen::Vector3d>& points);
/// An (N, 3) array of float points.
[[nodiscard]] py::array_t<double> from_points(const std::vector<Eigen::Vector3f>& points);

/// Runs a long library call with the GIL released and makes Ctrl-C stop it: hook() goes into the
/// call's `cancelled` option; from the thread that made the call it takes the GIL back at most
/// every few milliseconds and runs PyErr_CheckSignals; once that reports an exception
/// (KeyboardInterrupt from SIGINT, or whatever a Python signal handler raised) every thread's
/// poll returns true, the library throws Cancelled, and run() raises the Python exception in its
/// place. Python callbacks (progress) run with the GIL taken; an exception they raise stops the
/// call the same way and is raised by run().
class Interruptible {
 public:
  Interruptible();  // with the GIL held
  ~Interruptible();
  Interruptible(const Interruptible&) = delete;
  Interruptible& operator=(const Interruptible&) = delete;

  [[nodiscard]] CancelHook hook();

  /// Calls `f` with the GIL taken; an exception from it stops the computation (see above).
  template <class F>
  void call_python(F&& f) {
    if (stop_.load()) throw Cancelled();
    py::gil_scoped_acquire gil;
    try {
      f();
    } catch (py::error_already_set& e) {
      e.restore();
      store_python_error();
      throw Cancelled();
    }
  }

  template <class F>
  auto run(F&& f) -> decltype(f()) {
    try {
      py::gil_scoped_release release;
      return f();
    } catch (const Cancelled&) {
      raise_stored();
      throw;
    }
  }

 private:
  bool poll();
  void store_python_error();  // with the GIL held and a Python error set
  void raise_stored();        // with the GIL held

  std::thread::id caller_;
  std::atomic<bool> stop_{false};
  std::chrono::steady_clock::time_point next_check_;
  PyObject* type_ = nullptr;
  PyObject* value_ = nullptr;
  PyObject* traceback_ = nullptr;
};

void init_geometry(py::module_& m);
void init_planning(py::module_& m);
void init_planners(py::module_& m);
void init_files(py::module_& m);
void init_viewer(py::module_& m);  // when built with apps/viewer

}  // namespace sightline::python
