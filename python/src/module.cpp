// The _sightline extension module: exception types, the shared conversions, and the module
// definition (the bindings themselves are in the other translation units, one per library).

#include <cmath>

#include "bindings.hpp"

namespace sightline::python {

std::vector<Eigen::Vector3d> to_points(const DoubleArray& a, std::string_view what) {
  const bool one = a.ndim() == 1 && a.shape(0) == 3;
  if (!one && !(a.ndim() == 2 && a.shape(1) == 3)) {
    throw InputError(std::string(what) + ": expected an (N, 3) array of points or one point (3,)");
  }
  const auto n = static_cast<std::size_t>(one ? 1 : a.shape(0));
  std::vector<Eigen::Vector3d> points(n);
  const double* data = a.data();
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = Eigen::Vector3d(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
    if (!points[i].allFinite()) {
      throw InputError(std::string(what) + ": point " + std::to_string(i) + " is not finite");
    }
  }
  return points;
}

namespace {

template <class Point>
py::array_t<double> points_array(const std::vector<Point>& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      r(static_cast<py::ssize_t>(i), k) = static_cast<double>(points[i][k]);
    }
  }
  return a;
}

}  // namespace

py::array_t<double> from_points(const std::vector<Eigen::Vector3d>& points) {
  return points_array(points);
}
py::array_t<double> from_points(const std::vector<Eigen::Vector3f>& points) {
  return points_array(points);
}

Interruptible::Interruptible() : caller_(std::this_thread::get_id()) {}

Interruptible::~Interruptible() {
  Py_XDECREF(type_);
  Py_XDECREF(value_);
  Py_XDECREF(traceback_);
}

CancelHook Interruptible::hook() {
  return [this] { return poll(); };
}

bool Interruptible::poll() {
  if (stop_.load(std::memory_order_relaxed)) return true;
  // Python runs signal handlers in the main thread only, so only the caller's thread asks (the
  // TBB arenas of the library make the calling thread work too, so it polls often).
  if (std::this_thread::get_id() != caller_) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_check_) return false;
  next_check_ = now + std::chrono::milliseconds(5);
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() == 0) return false;
  store_python_error();
  return true;
}

void Interruptible::store_python_error() {
  if (type_ == nullptr) {
    PyErr_Fetch(&type_, &value_, &traceback_);
  } else {
    PyErr_Clear();  // the first error wins
  }
  stop_.store(true);
}

void Interruptible::raise_stored() {
  if (type_ == nullptr) return;
  PyErr_Restore(type_, value_, traceback_);
  type_ = value_ = traceback_ = nullptr;
  throw py::error_already_set();
}

}  // namespace sightline::python

PYBIND11_MODULE(_sightline, m) {
  namespace py = pybind11;
  using namespace sightline;
  m.doc() =
      "sightline: visibility-aware motion planning (Baumann 2009) -- occlusion boundaries, "
      "roadmaps, visibility planners and scene building from scans. Lengths in metres, angles "
      "in radians, poses as 4x4 numpy arrays, point sets as (N, 3) arrays.";

  // Bad input: the message names the input and the problem (the CLI prints the same text).
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad input (file, field or argument): the message names the input and the problem, as the "
      "sightline CLI prints it. A ValueError.";
  static py::exception<FileError> file_error(m, "FileError", input_error.ptr());
  file_error.doc() = "A file could not be read or written (missing, unreadable, not writable).";
  static py::exception<Cancelled> cancelled(m, "Cancelled", PyExc_RuntimeError);
  cancelled.doc() = "A computation stopped through its cancel hook.";
  // Tried in reverse order of registration: the most derived type first.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      PyErr_SetString(cancelled.ptr(), e.what());
    } catch (const FileError& e) {
      PyErr_SetString(file_error.ptr(), e.what());
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    }
  });

  python::init_geometry(m);
  python::init_planning(m);
  python::init_planners(m);
  python::init_files(m);
#ifdef SIGHTLINE_PYTHON_VIEWER
  python::init_viewer(m);
#endif
}
