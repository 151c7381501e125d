// The cmaplan._core extension module: the areas of expose_*.cpp, in order.

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "bindings.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array asArray(const py::handle& obj, const char* what) {
  if (obj.is_none()) throw std::invalid_argument(std::string(what) + ": expected an array, got None");
  Array a = Array::ensure(obj);
  if (!a) {
    throw std::invalid_argument(std::string(what) + ": expected an array of numbers, got " +
                                std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  return a;
}

std::string shapeOf(const Array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out += (i ? ", " : "") + std::to_string(a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

Pose poseFromData(const double* d, const std::string& what) {
  Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(d);
  if (!m.allFinite()) throw std::invalid_argument(what + ": expected finite values, got NaN or infinity");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double orthonormal_error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormal_error > 1e-6 || r.determinant() < 0) {
    throw std::invalid_argument(what + ": expected a rotation block with R R^T = I and det R = +1, got an error of " +
                                std::to_string(orthonormal_error) + " and det " + std::to_string(r.determinant()));
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw std::invalid_argument(what + ": expected a last row of [0, 0, 0, 1]");
  }
  Pose pose = Pose::Identity();
  // Re-orthonormalise so that small drift in user input does not accumulate downstream.
  pose.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

}  // namespace

Pose poseArg(const py::handle& obj, const char* what) {
  const Array a = asArray(obj, what);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw std::invalid_argument(std::string(what) + ": expected a 4x4 homogeneous matrix, got shape " + shapeOf(a));
  }
  return poseFromData(a.data(), what);
}

std::vector<Pose> posesArg(const py::handle& obj, const char* what) {
  const Array a = asArray(obj, what);
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4) {
    throw std::invalid_argument(std::string(what) + ": expected an array of shape (m, 4, 4), got shape " + shapeOf(a));
  }
  std::vector<Pose> poses;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    poses.push_back(poseFromData(a.data() + 16 * i, std::string(what) + "[" + std::to_string(i) + "]"));
  }
  return poses;
}

std::vector<Eigen::Vector3d> pointsArg(const py::handle& obj, const char* what) {
  const Eigen::MatrixXd m = matrixArg(obj, -1, 3, what);
  std::vector<Eigen::Vector3d> points(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) points[i] = m.row(i).transpose();
  return points;
}

Eigen::VectorXd vectorArg(const py::handle& obj, long n, const char* what) {
  const Array a = asArray(obj, what);
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n)) {
    throw std::invalid_argument(std::string(what) + ": expected shape (" + (n >= 0 ? std::to_string(n) : "n") +
                                ",), got shape " + shapeOf(a));
  }
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
  if (!v.allFinite()) throw std::invalid_argument(std::string(what) + ": expected finite values, got NaN or infinity");
  return v;
}

Eigen::MatrixXd matrixArg(const py::handle& obj, long rows, long cols, const char* what) {
  const Array a = asArray(obj, what);
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    throw std::invalid_argument(std::string(what) + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : "m") +
                                ", " + (cols >= 0 ? std::to_string(cols) : "n") + "), got shape " + shapeOf(a));
  }
  Eigen::MatrixXd m = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      a.data(), a.shape(0), a.shape(1));
  if (!m.allFinite()) throw std::invalid_argument(std::string(what) + ": expected finite values, got NaN or infinity");
  return m;
}

CollisionShape shapeArg(const py::handle& type_obj, const py::handle& size_obj, const py::handle& origin,
                        const std::string& what) {
  if (!py::isinstance<py::str>(type_obj)) {
    throw std::invalid_argument(what + ": expected the type as a string ('box', 'cylinder' or 'sphere'), got " +
                                std::string(py::str(py::type::of(type_obj).attr("__name__"))));
  }
  std::string type = type_obj.cast<std::string>();
  std::transform(type.begin(), type.end(), type.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (type != "box" && type != "cylinder" && type != "sphere") {
    throw std::invalid_argument(what + ": expected type 'box', 'cylinder' or 'sphere', got '" + type + "'");
  }
  CollisionShape shape;
  py::object size = py::reinterpret_borrow<py::object>(size_obj);
  if (py::isinstance<py::float_>(size) || py::isinstance<py::int_>(size)) size = py::make_tuple(size);
  const Eigen::VectorXd s = vectorArg(size, -1, (what + " size").c_str());
  auto requireSize = [&](long n, const char* meaning) {
    if (s.size() != n) {
      throw std::invalid_argument(what + ": a " + type + " expects size " + meaning + ", got " +
                                  std::to_string(s.size()) + " values");
    }
  };
  if (type == "box") {
    requireSize(3, "(x, y, z) full extents");
    shape.type = CollisionShape::Type::Box;
    shape.size = s;
  } else if (type == "cylinder") {
    requireSize(2, "(radius, length)");
    shape.type = CollisionShape::Type::Cylinder;
    shape.size = Eigen::Vector3d(s[0], s[1], 0);
  } else {  // a sphere: the type was checked above
    requireSize(1, "(radius,)");
    shape.type = CollisionShape::Type::Sphere;
    shape.size = Eigen::Vector3d(s[0], 0, 0);
  }
  shape.origin = origin.is_none() ? Pose::Identity() : poseArg(origin, (what + " origin").c_str());
  return shape;
}


py::array_t<double> posesToArray(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto view = out.mutable_unchecked<3>();
  for (size_t i = 0; i < poses.size(); ++i) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) view(i, r, c) = poses[i].matrix()(r, c);
    }
  }
  return out;
}

py::array_t<double> rowsToArray(const std::vector<Eigen::VectorXd>& rows, long cols) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(cols)});
  auto view = out.mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i) {
    for (long c = 0; c < cols; ++c) view(i, c) = rows[i][c];
  }
  return out;
}

std::function<bool()> pythonSignalPoll() {
  using Clock = std::chrono::steady_clock;
  auto next = std::make_shared<Clock::time_point>(Clock::now());
  return [next] {
    const Clock::time_point now = Clock::now();
    if (now < *next) return false;
    *next = now + std::chrono::milliseconds(20);
    py::gil_scoped_acquire acquire;
    return PyErr_CheckSignals() != 0;
  };
}

}  // namespace cmaplan::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "cmaplan's C++ core: robot model, IK, collision, movement primitives, planning.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cmaplan::FileNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    }
  });
  using namespace cmaplan::python;
  // Types used by later areas first: the robot model by collision, IK results by planning, ...
  exposeRobot(m);
  exposeCollision(m);
  exposeDtw(m);
  exposeMovementPrimitives(m);
  exposeTsr(m);
  exposeTrajectory(m);
  exposePlanning(m);
}
