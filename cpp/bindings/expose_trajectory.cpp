// Python bindings: JointTrajectory, TimingSettings, time parameterisation, retiming, concatenation,
// ValidationSettings, ValidationReport, validate_trajectory.

#include "bindings.hpp"
#include "cmaplan/planning/trajectory.hpp"
#include "cmaplan/planning/validator.hpp"

namespace cmaplan::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shapeText(const Array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out += (i ? ", " : "") + std::to_string(a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

Array arrayArg(const py::handle& obj, const char* what) {
  Array a = Array::ensure(obj);
  if (!a) throw std::invalid_argument(std::string(what) + ": expected an array of numbers");
  return a;
}

// A trajectory's content as given: NaN and unordered times are the validator's to report, so only
// the shapes are checked here.
JointTrajectory makeTrajectory(const py::object& times_obj, const py::object& positions_obj) {
  const Array times = arrayArg(times_obj, "times");
  const Array positions = arrayArg(positions_obj, "positions");
  if (times.ndim() != 1) throw std::invalid_argument("times: expected shape (n,), got shape " + shapeText(times));
  if (positions.ndim() != 2 || positions.shape(0) != times.shape(0)) {
    throw std::invalid_argument("positions: expected shape (n, dof) with n = len(times) = " +
                                std::to_string(times.shape(0)) + ", got shape " + shapeText(positions));
  }
  JointTrajectory tr;
  tr.times.assign(times.data(), times.data() + times.shape(0));
  for (py::ssize_t k = 0; k < positions.shape(0); ++k) {
    tr.positions.push_back(Eigen::Map<const Eigen::VectorXd>(positions.data() + k * positions.shape(1), positions.shape(1)));
  }
  return tr;
}

long dofOf(const JointTrajectory& tr) { return tr.positions.empty() ? 0 : static_cast<long>(tr.positions[0].size()); }

std::vector<Eigen::VectorXd> rowsOf(const Eigen::MatrixXd& m) {
  std::vector<Eigen::VectorXd> rows;
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(m.row(i).transpose());
  return rows;
}

template <typename T>
T settingsOr(const py::object& settings) {
  return settings.is_none() ? T{} : settings.cast<T>();
}

void exposeJointTrajectory(py::module_& m) {
  py::class_<JointTrajectory>(m, "JointTrajectory",
                              "Timed joint-space samples, linear between samples.\n\n"
                              "Finite differences: velocity on interval k is (q[k+1] - q[k]) / (t[k+1] - t[k]);\n"
                              "acceleration at an interior sample 2 (v[k] - v[k-1]) / (t[k+1] - t[k-1]); the\n"
                              "trajectory rests before its first and after its last sample.")
      .def(py::init(&makeTrajectory), py::arg("times"), py::arg("positions"),
           "Build from times (n,) [s] and positions (n, dof). Only the shapes are checked here;\n"
           "validate_trajectory reports NaN or times that do not increase.")
      .def_property_readonly("times", [](const JointTrajectory& t) { return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(t.times.data(), t.times.size())); },
                             "Sample times, shape (n,) [s].")
      .def_property_readonly("positions", [](const JointTrajectory& t) { return rowsToArray(t.positions, dofOf(t)); },
                             "Configurations, shape (n, dof).")
      .def_property_readonly("duration", &JointTrajectory::duration, "Last time minus first time [s].")
      .def_property_readonly("dof", [](const JointTrajectory& t) { return dofOf(t); })
      .def("__len__", &JointTrajectory::size)
      .def(
          "velocities", [](const JointTrajectory& t) { return rowsToArray(velocities(t), dofOf(t)); },
          "Velocity on every interval, shape (n - 1, dof).")
      .def(
          "accelerations", [](const JointTrajectory& t) { return rowsToArray(accelerations(t), dofOf(t)); },
          "Acceleration at every sample (rest at both ends), shape (n, dof).")
      .def(
          "sample",
          [](const JointTrajectory& t, const py::object& time) -> py::object {
            const Array ts = arrayArg(time, "t");
            if (ts.ndim() == 0) return py::cast(sample(t, *ts.data()));
            if (ts.ndim() != 1) throw std::invalid_argument("t: expected a time or shape (m,), got shape " + shapeText(ts));
            std::vector<Eigen::VectorXd> rows;
            for (py::ssize_t i = 0; i < ts.shape(0); ++i) rows.push_back(sample(t, ts.data()[i]));
            return rowsToArray(rows, dofOf(t));
          },
          py::arg("t"),
          "Position at time t (dof,), or at times t (m,) -> (m, dof), by linear interpolation; held at\n"
          "the ends outside [times[0], times[-1]].")
      .def("__repr__", [](const JointTrajectory& t) {
        return "JointTrajectory(samples=" + std::to_string(t.size()) + ", dof=" + std::to_string(dofOf(t)) +
               ", duration=" + std::to_string(t.duration()) + ")";
      });
}

void exposeTiming(py::module_& m) {
  bindSettings<TimingSettings>(m, "TimingSettings", "How fast a time parameterisation may move.", [](auto& c) {
    c.def_readwrite("velocity_scale", &TimingSettings::velocity_scale, "fraction of the velocity limits, (0, 1]")
        .def_readwrite("acceleration_scale", &TimingSettings::acceleration_scale,
                       "fraction of the acceleration limits, (0, 1]")
        .def_readwrite("resolution", &TimingSettings::resolution,
                       "largest joint step between samples when densifying a path [rad]");
  });
  m.attr("DEFAULT_VELOCITY_LIMIT") = kDefaultVelocityLimit;
  m.attr("DEFAULT_ACCELERATION_LIMIT") = kDefaultAccelerationLimit;

  m.def(
      "effective_limits",
      [](const RobotModel& robot, double velocity_scale, double acceleration_scale) {
        const JointLimits l = effectiveLimits(robot, velocity_scale, acceleration_scale);
        return py::make_tuple(l.velocity, l.acceleration);
      },
      py::arg("robot"), py::arg("velocity_scale") = 1.0, py::arg("acceleration_scale") = 1.0,
      "The (velocity (dof,), acceleration (dof,)) limits a timing respects: the robot's, with\n"
      "DEFAULT_VELOCITY_LIMIT / DEFAULT_ACCELERATION_LIMIT where unknown, times the scales.");
  m.def(
      "time_parameterize_path",
      [](const RobotModel& robot, const py::object& waypoints, const py::object& settings) {
        const std::vector<Eigen::VectorXd> w = rowsOf(matrixArg(waypoints, -1, robot.dof(), "waypoints"));
        const TimingSettings s = settingsOr<TimingSettings>(settings);
        py::gil_scoped_release release;
        return timeParameterizePath(robot, w, s);
      },
      py::arg("robot"), py::arg("waypoints"), py::arg("settings") = py::none(),
      "Time-optimal rest-to-rest timing of the piecewise-linear path through waypoints (m, dof).\n\n"
      "The path is densified to settings.resolution; joint velocities and accelerations (finite\n"
      "differences) stay within effective_limits(robot, scales); sharp corners are passed nearly at\n"
      "rest. Phase-plane forward-backward pass (Kunz and Stilman, RSS 2012), on the samples.\n\n"
      "Returns\n-------\nJointTrajectory\n    Passes through every waypoint, starts at time 0.");
  m.def(
      "retime_timed_path",
      [](const RobotModel& robot, const py::object& times, const py::object& positions, const py::object& settings) {
        const Eigen::VectorXd t = vectorArg(times, -1, "times");
        const Eigen::MatrixXd q = matrixArg(positions, t.size(), robot.dof(), "positions");
        const TimingSettings s = settingsOr<TimingSettings>(settings);
        py::gil_scoped_release release;
        return retimeTimedPath(robot, std::vector<double>(t.data(), t.data() + t.size()), rowsOf(q), s);
      },
      py::arg("robot"), py::arg("times"), py::arg("positions"), py::arg("settings") = py::none(),
      "Retime a timed path, times (n,) and positions (n, dof), e.g. a DMP's IK trace.\n\n"
      "Intervals keep their durations where the limits allow and are stretched where they do not;\n"
      "the result rests at both ends (a moving end is braked on its last samples). Same positions,\n"
      "times strictly increasing from times[0].");
  m.def("concatenate_trajectories", &concatenate, py::arg("a"), py::arg("b"),
        "a followed by b; b must start where a ends (within 1e-9), its first sample is dropped and\n"
        "its times shifted.");
}

void exposeValidator(py::module_& m) {
  bindSettings<ValidationSettings>(m, "ValidationSettings", "What validate_trajectory checks, and how strictly.",
                                   [](auto& c) {
    c.def_readwrite("resolution", &ValidationSettings::resolution, "joint step of the edge checks [rad]")
        .def_readwrite("max_joint_step", &ValidationSettings::max_joint_step,
                       "largest allowed joint change between consecutive samples [rad]")
        .def_readwrite("check_limits", &ValidationSettings::check_limits, "check joint position limits")
        .def_readwrite("velocity_tolerance", &ValidationSettings::velocity_tolerance, "allowed overshoot factor, >= 1")
        .def_readwrite("acceleration_tolerance", &ValidationSettings::acceleration_tolerance,
                       "allowed overshoot factor, >= 1")
        .def_readwrite("check_dynamics", &ValidationSettings::check_dynamics,
                       "check finite-difference velocities and accelerations")
        .def_readwrite("upright_begin", &ValidationSettings::upright_begin, "first sample of the upright range")
        .def_readwrite("upright_end", &ValidationSettings::upright_end, "end (exclusive) of the upright range")
        .def_readwrite("upright_axis", &ValidationSettings::upright_axis,
                       "axis (3,) in the tool frame that must stay along the world's +z")
        .def_readwrite("upright_tolerance", &ValidationSettings::upright_tolerance, "[rad]")
        .def_readwrite("max_problems", &ValidationSettings::max_problems, "problems listed (all are counted)");
  });

  py::class_<ValidationReport>(m, "ValidationReport", "The outcome of validate_trajectory; true when valid.")
      .def_readonly("valid", &ValidationReport::valid)
      .def_readonly("problems", &ValidationReport::problems,
                    "The first max_problems problems, e.g. 'sample 41: in collision (panda_hand - box)'.")
      .def_readonly("problem_count", &ValidationReport::problem_count, "All problems found.")
      .def("summary", &ValidationReport::summary)
      .def("__bool__", [](const ValidationReport& r) { return r.valid; })
      .def("__str__", &ValidationReport::summary)
      .def("__repr__", [](const ValidationReport& r) {
        return "ValidationReport(valid=" + std::string(r.valid ? "True" : "False") +
               ", problem_count=" + std::to_string(r.problem_count) + ")";
      });

  m.def(
      "validate_trajectory",
      [](const CollisionWorld& world, const JointTrajectory& trajectory, const py::object& settings) {
        const ValidationSettings s = settingsOr<ValidationSettings>(settings);
        py::gil_scoped_release release;
        return validateTrajectory(world, trajectory, s);
      },
      py::arg("world"), py::arg("trajectory"), py::arg("settings") = py::none(),
      "Check a JointTrajectory against the world: shape, finiteness and increasing times; every\n"
      "sample (limits, collisions); every edge at settings.resolution; joint jumps; finite-difference\n"
      "velocities and accelerations; the upright range. Bad settings raise ValueError; problems of\n"
      "the trajectory are reported.\n\n"
      "Returns\n-------\nValidationReport\n    .valid, .problems (list of str), .problem_count; bool(report) is .valid.");
}

}  // namespace

void exposeTrajectory(py::module_& m) {
  exposeJointTrajectory(m);
  exposeTiming(m);
  exposeValidator(m);
}

}  // namespace cmaplan::python
