// Python bindings: TaskSpaceRegion and TsrCoordinates.

#include <random>

#include "bindings.hpp"
#include "cmaplan/planning/task_space_region.hpp"

namespace cmaplan::python {
namespace {

TsrBounds boundsArg(const py::handle& obj) { return matrixArg(obj, 6, 2, "Bw"); }

Vector6d vector6Arg(const py::handle& obj, const char* what) { return vectorArg(obj, 6, what); }

void exposeRegion(py::module_& m) {
  py::enum_<TsrCoordinates>(m, "TsrCoordinates",
                            "How rows 0 and 1 of Bw read: CARTESIAN (x, y) or CYLINDRICAL (radius, azimuth about\n"
                            "w's z axis).")
      .value("CARTESIAN", TsrCoordinates::Cartesian)
      .value("CYLINDRICAL", TsrCoordinates::Cylindrical);

  py::class_<TaskSpaceRegion>(
      m, "TaskSpaceRegion",
      "A Task Space Region (Berenson, Srinivasa, Kuffner, IJRR 2011).\n\n"
      "Poses e with T0_w^-1 e Tw_e^-1 = D and D's (x, y, z, roll, pitch, yaw) within Bw, where\n"
      "R = Rz(yaw) Ry(pitch) Rx(roll). Angles compare modulo 2 pi; a range spans at most 2 pi.\n\n"
      "Parameters\n----------\nT0_w : (4, 4) array\n    The region's frame w in the world.\n"
      "Tw_e : (4, 4) array\n    The end-effector frame in w's displaced frame.\n"
      "Bw : (6, 2) array\n    Lower and upper bounds [m, rad] per coordinate.\n"
      "coordinates : TsrCoordinates\n    CYLINDRICAL reads rows 0 and 1 as radius and azimuth.")
      .def(py::init([](const py::object& T0_w, const py::object& Tw_e, const py::object& Bw, TsrCoordinates c) {
             return TaskSpaceRegion(poseArg(T0_w, "T0_w"), poseArg(Tw_e, "Tw_e"), boundsArg(Bw), c);
           }),
           py::arg("T0_w"), py::arg("Tw_e"), py::arg("Bw"), py::arg("coordinates") = TsrCoordinates::Cartesian)
      .def_property_readonly("T0_w", [](const TaskSpaceRegion& t) { return poseToMatrix(t.T0_w()); })
      .def_property_readonly(
          "centre", [](const TaskSpaceRegion& t) { return poseToMatrix(t.centre()); },
          "the pose at the middle of every bound")
      .def_property_readonly("Tw_e", [](const TaskSpaceRegion& t) { return poseToMatrix(t.Tw_e()); })
      .def_property_readonly("Bw", [](const TaskSpaceRegion& t) { return Eigen::MatrixXd(t.Bw()); })
      .def_property_readonly("coordinates", &TaskSpaceRegion::coordinates)
      .def(
          "sample",
          [](const TaskSpaceRegion& t, int n, std::uint64_t seed) {
            std::mt19937_64 rng(seed);
            std::vector<Pose> poses;
            {
              py::gil_scoped_release release;
              poses = t.sample(n, rng);
            }
            return posesToArray(poses);
          },
          py::arg("n"), py::arg("seed"),
          "Draw n poses, each coordinate uniform within Bw (area-uniform for CYLINDRICAL).\n\n"
          "Returns\n-------\n(n, 4, 4) array\n    End-effector poses in the world; the same seed gives the same poses.")
      .def(
          "distance", [](const TaskSpaceRegion& t, const py::object& pose) { return t.distance(poseArg(pose, "pose")); },
          py::arg("pose"), "Norm of the excess of a (4, 4) pose beyond the bounds [m and rad mixed]; 0 inside.")
      .def(
          "distances",
          [](const TaskSpaceRegion& t, const py::object& poses) {
            const std::vector<Pose> p = posesArg(poses, "poses");
            Eigen::VectorXd d(p.size());
            for (size_t i = 0; i < p.size(); ++i) d[i] = t.distance(p[i]);
            return d;
          },
          py::arg("poses"), "distance() of each pose of an (m, 4, 4) array; returns (m,).")
      .def(
          "excess",
          [](const TaskSpaceRegion& t, const py::object& pose) {
            Vector6d e;
            t.distance(poseArg(pose, "pose"), &e);
            return Eigen::VectorXd(e);
          },
          py::arg("pose"),
          "The (6,) excess (dx, dy, dz, droll, dpitch, dyaw) beyond the bounds in w; its norm is distance().")
      .def(
          "contains",
          [](const TaskSpaceRegion& t, const py::object& pose, double tolerance) {
            return t.contains(poseArg(pose, "pose"), tolerance);
          },
          py::arg("pose"), py::arg("tolerance") = 1e-9, "True when distance(pose) <= tolerance.")
      .def(
          "relaxed",
          [](const TaskSpaceRegion& t, const py::object& step) { return t.relaxed(vector6Arg(step, "step")); },
          py::arg("step"),
          "A copy with the bounds widened by step (6,) >= 0 on each side; angular ranges stop at 2 pi.")
      .def("__repr__", [](const TaskSpaceRegion& t) {
        std::string out = "TaskSpaceRegion(";
        for (int row = 0; row < 6; ++row) {
          out += std::string(row ? ", " : "") + t.coordinateName(row) + "=[" + std::to_string(t.Bw()(row, 0)) +
                 ", " + std::to_string(t.Bw()(row, 1)) + "]";
        }
        return out + ")";
      });
}

}  // namespace

void exposeTsr(py::module_& m) {
  exposeRegion(m);
}

}  // namespace cmaplan::python
