#pragma once
// Shared pieces of the Python bindings. Each area has one expose_<area>.cpp with one entry point,
// declared here; module.cpp calls them in order (types used by later areas first).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <string>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan::python {

namespace py = pybind11;

// The areas, in the order module.cpp adds them.
void exposeRobot(py::module_& m);
void exposeCollision(py::module_& m);
void exposeDtw(py::module_& m);
void exposeMovementPrimitives(py::module_& m);
void exposeTsr(py::module_& m);
void exposeTrajectory(py::module_& m);
void exposePlanning(py::module_& m);

/// Points (m, 3), finite.
std::vector<Eigen::Vector3d> pointsArg(const py::handle& obj, const char* what);
/// A 4x4 homogeneous matrix from Python (numpy array, nested lists) to a Pose; raises ValueError
/// naming `what` for a wrong shape, non-finite values or a rotation block that is not a rotation.
Pose poseArg(const py::handle& obj, const char* what);
/// A stack of poses, shape (m, 4, 4).
std::vector<Pose> posesArg(const py::handle& obj, const char* what);
/// A finite vector; `n` < 0 accepts any length.
Eigen::VectorXd vectorArg(const py::handle& obj, long n, const char* what);
/// A collision primitive from Python, the one shape parser of the bindings: `type` "box" (`size` its
/// full extents, 3), "cylinder" (radius, length) or "sphere" (radius), placed by `origin` (4x4, or
/// None: identity); errors name `what`.
CollisionShape shapeArg(const py::handle& type, const py::handle& size, const py::handle& origin,
                        const std::string& what);
/// A finite 2-D array; `rows` or `cols` < 0 accepts any extent.
Eigen::MatrixXd matrixArg(const py::handle& obj, long rows, long cols, const char* what);

/// A stop test for a long native loop that runs without the GIL: true once Python has a pending
/// signal (Ctrl-C), whose exception is then set. It takes the GIL at most every 20 ms, so a busy
/// loop may poll it freely; the caller raises with `if (PyErr_Occurred()) throw py::error_already_set()`.
std::function<bool()> pythonSignalPoll();

inline Eigen::Matrix4d poseToMatrix(const Pose& pose) { return pose.matrix(); }
py::array_t<double> posesToArray(const std::vector<Pose>& poses);
py::array_t<double> rowsToArray(const std::vector<Eigen::VectorXd>& rows, long cols);

/// Binds a plain settings struct: keyword constructor that rejects unknown names, read-write
/// fields, and a __repr__ listing every field. `fields` adds each member with def_readwrite.
template <typename T, typename Fields>
py::class_<T> bindSettings(py::module_& m, const char* name, const char* doc, Fields fields) {
  py::class_<T> cls(m, name, doc);
  fields(cls);
  cls.def(py::init([cls, name](py::kwargs kwargs) {
    T value{};
    py::object obj = py::cast(&value, py::return_value_policy::reference);
    for (auto item : kwargs) {
      const std::string key = py::str(item.first);
      if (!py::hasattr(cls, key.c_str()) || key.rfind("_", 0) == 0) {
        throw std::invalid_argument(std::string(name) + ": unknown field '" + key + "'");
      }
      py::setattr(obj, key.c_str(), item.second);
    }
    return value;
  }));
  cls.def("__repr__", [name](const py::object& self) {
    std::string out = std::string(name) + "(";
    bool first = true;
    for (auto attr : py::module_::import("builtins").attr("dir")(py::type::of(self))) {
      const std::string key = py::str(attr);
      if (key.rfind("_", 0) == 0) continue;
      py::object value = self.attr(key.c_str());
      if (PyCallable_Check(value.ptr())) continue;
      out += (first ? "" : ", ") + key + "=" + std::string(py::repr(value));
      first = false;
    }
    return out + ")";
  });
  return cls;
}

}  // namespace cmaplan::python
