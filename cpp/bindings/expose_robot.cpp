// Python bindings: RobotModel, IkSettings, IkSolver.

#include "bindings.hpp"
#include "cmaplan/robot/ik.hpp"

namespace cmaplan::python {
namespace {

RobotModelOptions makeOptions(const std::string& base_link, const std::string& tip_link, const py::object& tool,
                              const py::object& base_pose, const py::object& acceleration_limits) {
  RobotModelOptions options;
  options.base_link = base_link;
  options.tip_link = tip_link;
  if (!tool.is_none()) options.tool = poseArg(tool, "tool");
  if (!base_pose.is_none()) options.base_pose = poseArg(base_pose, "base_pose");
  if (!acceleration_limits.is_none()) {
    const Eigen::VectorXd a = vectorArg(acceleration_limits, -1, "acceleration_limits");
    options.acceleration_limits.assign(a.data(), a.data() + a.size());
  }
  return options;
}

Eigen::VectorXd configurationArg(const RobotModel& robot, const py::handle& q, const char* what) {
  return vectorArg(q, robot.dof(), what);
}

void exposeRobotModel(py::module_& m) {
  py::class_<RobotModel> cls(m, "RobotModel",
                             "A serial chain read from a URDF: forward kinematics, Jacobian, limits.\n\n"
                             "Poses are 4x4 homogeneous matrices in the world frame; configurations are\n"
                             "arrays of shape (dof,).");
  cls.def_static(
         "from_urdf_file",
         [](const std::string& path, const std::string& base, const std::string& tip, const py::object& tool,
            const py::object& base_pose, const py::object& accel) {
           return RobotModel::fromUrdfFile(path, makeOptions(base, tip, tool, base_pose, accel));
         },
         py::arg("path"), py::arg("base_link"), py::arg("tip_link"), py::kw_only(), py::arg("tool") = py::none(), py::arg("base_pose") = py::none(),
         py::arg("acceleration_limits") = py::none(),
         "Load the chain from base_link to tip_link of a URDF file. Raises FileNotFoundError or ValueError.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& base, const std::string& tip, const py::object& tool,
             const py::object& base_pose, const py::object& accel) {
            return RobotModel::fromUrdfString(xml, makeOptions(base, tip, tool, base_pose, accel));
          },
          py::arg("urdf"), py::arg("base_link"), py::arg("tip_link"), py::kw_only(), py::arg("tool") = py::none(),
          py::arg("base_pose") = py::none(), py::arg("acceleration_limits") = py::none(),
          "Parse URDF text. Raises ValueError for malformed XML or unknown links.")
      .def_static("builtin", &RobotModel::builtin, py::arg("name"),
                  "A shipped robot ('panda': panda_link0 to panda_hand; 'kuka_iiwa').")
      .def_static("builtin_names", &RobotModel::builtinNames)
      .def_static("builtin_urdf", &RobotModel::builtinUrdf, py::arg("name"), "The URDF text of a shipped robot.")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("dof", &RobotModel::dof)
      .def_property_readonly("base_link", [](const RobotModel& r) { return r.options().base_link; })
      .def_property_readonly("tip_link", [](const RobotModel& r) { return r.options().tip_link; })
      .def_property_readonly("joint_names", &RobotModel::jointNames)
      .def_property_readonly("link_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (const auto& l : r.links()) names.push_back(l.name);
                               return names;
                             })
      .def_property_readonly("lower_limits", &RobotModel::lowerLimits)
      .def_property_readonly("upper_limits", &RobotModel::upperLimits)
      .def_property_readonly("velocity_limits", &RobotModel::velocityLimits)
      .def_property_readonly("acceleration_limits", &RobotModel::accelerationLimits,
                             "Acceleration limits; 0 where unknown (URDF has no such field).")
      .def_property_readonly("tool", [](const RobotModel& r) { return poseToMatrix(r.options().tool); })
      .def_property_readonly("base_pose", [](const RobotModel& r) { return poseToMatrix(r.options().base_pose); })
      .def(
          "with_tool", [](const RobotModel& r, const py::object& tool) { return r.withTool(poseArg(tool, "tool")); },
          py::arg("tool"), "A copy with another fixed tool frame after the tip.")
      .def(
          "with_base_pose",
          [](const RobotModel& r, const py::object& pose) { return r.withBasePose(poseArg(pose, "base_pose")); },
          py::arg("base_pose"), "A copy with the base placed elsewhere in the world.")
      .def(
          "within_limits",
          [](const RobotModel& r, const py::object& q, double tolerance) {
            return r.withinLimits(configurationArg(r, q, "q"), tolerance);
          },
          py::arg("q"), py::arg("tolerance") = 0.0)
      .def(
          "tool_pose",
          [](const RobotModel& r, const py::object& q) { return poseToMatrix(r.toolPose(configurationArg(r, q, "q"))); },
          py::arg("q"), "Tool pose (4x4) in the world.")
      .def(
          "tool_poses",
          [](const RobotModel& r, const py::object& qs) {
            const Eigen::MatrixXd q = matrixArg(qs, -1, r.dof(), "qs");
            std::vector<Pose> poses(q.rows());
            {
              py::gil_scoped_release release;
              for (Eigen::Index i = 0; i < q.rows(); ++i) poses[i] = r.toolPose(q.row(i).transpose());
            }
            return posesToArray(poses);
          },
          py::arg("qs"), "Tool poses for a batch of configurations (m, dof) -> (m, 4, 4).")
      .def(
          "link_poses",
          [](const RobotModel& r, const py::object& q) {
            std::vector<Pose> poses;
            r.linkPoses(configurationArg(r, q, "q"), poses);
            return posesToArray(poses);
          },
          py::arg("q"), "World pose of every link, in link_names order: shape (links, 4, 4).")
      .def(
          "link_pose",
          [](const RobotModel& r, const py::object& q, const std::string& link) {
            return poseToMatrix(r.linkPose(configurationArg(r, q, "q"), link));
          },
          py::arg("q"), py::arg("link"))
      .def(
          "jacobian", [](const RobotModel& r, const py::object& q) { return r.jacobian(configurationArg(r, q, "q")); },
          py::arg("q"), "Geometric Jacobian (6, dof) of the tool frame in the world: rows [v; omega].")
      .def("__repr__", [](const RobotModel& r) {
        return "RobotModel('" + r.name() + "', " + r.options().base_link + " -> " + r.options().tip_link +
               ", dof=" + std::to_string(r.dof()) + ")";
      });
}

void exposeIk(py::module_& m) {
  py::enum_<IkMode>(m, "IkMode", "TRAC-IK's solve types: first solution, or nearest the seed within the budget.")
      .value("SPEED", IkMode::Speed)
      .value("DISTANCE", IkMode::Distance);

  bindSettings<IkSettings>(m, "IkSettings", "Budget, tolerances and mode of an IkSolver.", [](auto& c) {
    c.def_readwrite("timeout", &IkSettings::timeout,
                    "wall-clock budget per solve [s], 0 to 60; 0: none (max_restarts ends the solve)")
        .def_readwrite("max_restarts", &IkSettings::max_restarts,
                       "random restarts per solve, at most 100000; < 0: until timeout")
        .def_readwrite("max_iterations", &IkSettings::max_iterations, "Newton iterations per attempt, 1 to 10000")
        .def_readwrite("position_tolerance", &IkSettings::position_tolerance, "[m]")
        .def_readwrite("orientation_tolerance", &IkSettings::orientation_tolerance, "[rad]")
        .def_readwrite("mode", &IkSettings::mode)
        .def_readwrite("distance_solutions", &IkSettings::distance_solutions,
                       "DISTANCE mode: stop after this many solutions (0: use the whole budget)")
        .def_readwrite("seed", &IkSettings::seed);
  });
  bindSettings<IkTraceSettings>(m, "IkTraceSettings", "Continuity bound and retries of IkSolver.trace.", [](auto& c) {
    c.def_readwrite("max_joint_jump", &IkTraceSettings::max_joint_jump, "largest |dq_i| between waypoints")
        .def_readwrite("local_restarts", &IkTraceSettings::local_restarts, "perturbed retries per waypoint, 0 to 10000")
        .def_readwrite("restart_spread", &IkTraceSettings::restart_spread, "std-dev of the perturbations")
        .def_readwrite("null_space_steps", &IkTraceSettings::null_space_steps,
                       "the first 2 x this many retries swing the arm along its self-motion by +-1, +-2, ... "
                       "restart_spread; 0: all at random");
  });

  py::class_<IkResult>(m, "IkResult")
      .def_readonly("success", &IkResult::success)
      .def_readonly("q", &IkResult::q)
      .def_readonly("position_error", &IkResult::position_error)
      .def_readonly("orientation_error", &IkResult::orientation_error)
      .def_readonly("attempts", &IkResult::attempts)
      .def_readonly("iterations", &IkResult::iterations)
      .def("__bool__", [](const IkResult& r) { return r.success; })
      .def("__repr__", [](const IkResult& r) {
        return "IkResult(success=" + std::string(r.success ? "True" : "False") +
               ", position_error=" + std::to_string(r.position_error) +
               ", orientation_error=" + std::to_string(r.orientation_error) + ")";
      });

  py::class_<IkTrace>(m, "IkTrace")
      .def_property_readonly("path",
                             [](const IkTrace& t) {
                               return rowsToArray(t.path, t.path.empty() ? 0 : static_cast<long>(t.path[0].size()));
                             })
      .def_readonly("traced", &IkTrace::traced)
      .def_readonly("completion", &IkTrace::completion)
      .def_readonly("max_jump", &IkTrace::max_jump)
      .def("__repr__", [](const IkTrace& t) {
        return "IkTrace(traced=" + std::to_string(t.traced) + ", completion=" + std::to_string(t.completion) +
               ", max_jump=" + std::to_string(t.max_jump) + ")";
      });

  py::class_<IkSolver>(m, "IkSolver", "Damped least-squares IK with random restarts (one per thread).")
      .def(py::init([](const RobotModel& robot, const py::object& settings) {
             return IkSolver(robot, settings.is_none() ? IkSettings{} : settings.cast<IkSettings>());
           }),
           py::arg("robot"), py::arg("settings") = py::none())
      .def_property("settings", &IkSolver::settings, &IkSolver::setSettings)
      .def_property_readonly("robot", &IkSolver::robot)
      .def("reseed", &IkSolver::reseed, py::arg("seed"))
      .def("random_configuration", &IkSolver::randomConfiguration)
      .def(
          "solve",
          [](IkSolver& s, const py::object& target, const py::object& seed) {
            const Pose t = poseArg(target, "target");
            const Eigen::VectorXd q0 = configurationArg(s.robot(), seed, "seed");
            IkResult result;
            {
              py::gil_scoped_release release;
              result = s.solve(t, q0, pythonSignalPoll());
            }
            if (PyErr_Occurred()) throw py::error_already_set();
            return result;
          },
          py::arg("target"), py::arg("seed"),
          "Solve for a 4x4 tool pose from a seed configuration; Ctrl-C raises KeyboardInterrupt.")
      .def(
          "trace",
          [](IkSolver& s, const py::object& poses, const py::object& seed, const py::object& settings) {
            const std::vector<Pose> p = posesArg(poses, "poses");
            const Eigen::VectorXd q0 = configurationArg(s.robot(), seed, "seed");
            const IkTraceSettings ts = settings.is_none() ? IkTraceSettings{} : settings.cast<IkTraceSettings>();
            IkTrace trace;
            {
              py::gil_scoped_release release;
              trace = s.trace(p, q0, ts, {}, pythonSignalPoll());
            }
            if (PyErr_Occurred()) throw py::error_already_set();
            return trace;
          },
          py::arg("poses"), py::arg("seed"), py::arg("settings") = py::none(),
          "Follow poses (m, 4, 4) from a seed, bounded joint jumps; returns path, completion, max_jump.\n"
          "Ctrl-C raises KeyboardInterrupt.");
}

}  // namespace

void exposeRobot(py::module_& m) {
  exposeRobotModel(m);
  exposeIk(m);
}

}  // namespace cmaplan::python
