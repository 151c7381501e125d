// Python bindings: Generalisation, DmpSettings, ObstaclePotentialSettings, Superquadric,
// ObstaclePotential, DmpRollout, CartesianDmp.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>

#include "bindings.hpp"
#include "cmaplan/collision/collision_world.hpp"
#include "cmaplan/dmp/cartesian_dmp.hpp"
#include "cmaplan/dmp/obstacle_potential.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan::python {
namespace {

py::array_t<double> vectorsToArray(const std::vector<Eigen::Vector3d>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int c = 0; c < 3; ++c) view(i, c) = rows[i][c];
  }
  return out;
}

py::array_t<double> timesToArray(const std::vector<double>& t) {
  py::array_t<double> out(static_cast<py::ssize_t>(t.size()));
  std::copy(t.begin(), t.end(), out.mutable_data());
  return out;
}

Eigen::Vector3d pointArg(const py::handle& obj, const char* what) { return vectorArg(obj, 3, what); }

// A CollisionWorld's obstacles, or a list whose items are (type, size, pose) or (CollisionShape, pose):
// the same scene feeds collision checking and the potential field.
void addObstacles(ObstaclePotential& potential, const py::handle& obstacles) {
  std::vector<Superquadric> fitted;  // added at once: the kernel's lanes are laid out once
  const ObstaclePotentialSettings& settings = potential.settings();
  if (py::isinstance<CollisionWorld>(obstacles)) {
    for (const Obstacle& o : obstacles.cast<const CollisionWorld&>().obstacles()) {
      fitted.push_back(Superquadric::fit(o.shape, o.pose, settings));
    }
    potential.add(fitted);
    return;
  }
  if (!py::isinstance<py::sequence>(obstacles) || py::isinstance<py::str>(obstacles)) {
    throw std::invalid_argument(
        "obstacles: expected a list of (type, size, pose) or (CollisionShape, pose) tuples, "
        "a CollisionWorld or an ObstaclePotential, got " +
        std::string(py::str(py::type::of(obstacles).attr("__name__"))));
  }
  const py::sequence list = py::reinterpret_borrow<py::sequence>(obstacles);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string what = "obstacles[" + std::to_string(i) + "]";
    const py::object item = list[i];
    const bool sequence = py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item);
    if (sequence && py::len(item) == 2 &&
        py::isinstance<CollisionShape>(py::reinterpret_borrow<py::sequence>(item)[0])) {
      const py::sequence t = py::reinterpret_borrow<py::sequence>(item);
      fitted.push_back(
          Superquadric::fit(t[0].cast<CollisionShape>(), poseArg(t[1], (what + " pose").c_str()), settings));
      continue;
    }
    if (!sequence || py::len(item) != 3) {
      throw std::invalid_argument(what + ": expected a (type, size, pose) or (CollisionShape, pose) tuple");
    }
    const py::sequence t = py::reinterpret_borrow<py::sequence>(item);
    const CollisionShape shape = shapeArg(t[0], t[1], py::none(), what);
    fitted.push_back(Superquadric::fit(shape, poseArg(t[2], (what + " pose").c_str()), settings));
  }
  potential.add(fitted);
}

// None, an ObstaclePotential (borrowed: the caller's object outlives the call), or a list of
// (type, size, pose) fitted with `settings`.
struct PotentialArg {
  const ObstaclePotential* get() const { return owned ? owned.get() : borrowed; }
  const ObstaclePotential* borrowed = nullptr;
  std::unique_ptr<ObstaclePotential> owned;
};

PotentialArg potentialArg(const py::object& obstacles, const py::object& settings) {
  PotentialArg out;
  if (obstacles.is_none()) return out;
  if (py::isinstance<ObstaclePotential>(obstacles)) {
    if (!settings.is_none()) {
      throw std::invalid_argument(
          "potential_settings: only applies to a list of obstacles; an ObstaclePotential "
          "carries its own settings");
    }
    out.borrowed = &obstacles.cast<const ObstaclePotential&>();
    return out;
  }
  out.owned = std::make_unique<ObstaclePotential>(settings.is_none() ? ObstaclePotentialSettings{}
                                                                     : settings.cast<ObstaclePotentialSettings>());
  addObstacles(*out.owned, obstacles);
  return out;
}

void exposeSettings(py::module_& m) {
  py::enum_<Generalisation>(
      m, "Generalisation",
      "How a CartesianDmp's forcing term follows a new start and goal (DMP++ rotation-dilatation).")
      .value("ROTATION_DILATATION", Generalisation::RotationDilatation,
             "S = s R, R the minimal rotation between the learned and the new g - x0")
      .value("Z_ROTATION_DILATATION", Generalisation::ZRotationDilatation,
             "S = R_z diag(s_h, s_h, s_v): rotation about world z, horizontal and vertical extents scaled apart")
      .value("Z_ROTATION_HORIZONTAL_DILATATION", Generalisation::ZRotationHorizontalDilatation,
             "S = R_z diag(s_h, s_h, 1): as Z_ROTATION_DILATATION, the vertical part as learned")
      .value("NONE", Generalisation::None, "S = I: the forcing term as learned");

  bindSettings<DmpSettings>(m, "DmpSettings", "Parameters of a CartesianDmp (times in s, lengths in m).", [](auto& c) {
    c.def_readwrite("stiffness", &DmpSettings::stiffness, "K (1050)")
        .def_readwrite("damping", &DmpSettings::damping, "D; < 0: 2 sqrt(K)")
        .def_readwrite("alpha_s", &DmpSettings::alpha_s, "canonical decay (4)")
        .def_readwrite("n_basis", &DmpSettings::n_basis, "Gaussian basis functions per dimension (50)")
        .def_readwrite("regularisation", &DmpSettings::regularisation, "ridge coefficient (1e-8)")
        .def_readwrite("smoothing_window", &DmpSettings::smoothing_window,
                       "odd moving-average window on the demonstration's derivatives; <= 1: none")
        .def_readwrite("tau", &DmpSettings::tau, "execution time; <= 0: the demonstration's duration")
        .def_readwrite("dt", &DmpSettings::dt, "rollout step (0.01); <= 0: the demonstration's mean step")
        .def_readwrite("substeps", &DmpSettings::substeps, "integration sub-steps per rollout step (1)")
        .def_readwrite("settle_time", &DmpSettings::settle_time, "extra time after tau to settle on the goal (0)")
        .def_readwrite("generalisation", &DmpSettings::generalisation)
        .def_readwrite("rotate_orientation_forcing", &DmpSettings::rotate_orientation_forcing,
                       "rotate the orientation forcing term by R too (True)")
        .def_readwrite("min_extent", &DmpSettings::min_extent, "start-goal vectors shorter than this are zero [m]")
        .def_readwrite("torque_gain", &DmpSettings::torque_gain,
                       "gain on the control points' obstacle torque (0: position only)");
  });

  bindSettings<ObstaclePotentialSettings>(
      m, "ObstaclePotentialSettings",
      "Gains, superquadric fitting and guards of the volumetric obstacle potentials (Ginesi et al. 2019, 2021).",
      [](auto& c) {
        c.def_readwrite("static_gain", &ObstaclePotentialSettings::static_gain, "A (10)")
            .def_readwrite("static_eta", &ObstaclePotentialSettings::static_eta, "eta of the static term (1)")
            .def_readwrite("dynamic_gain", &ObstaclePotentialSettings::dynamic_gain, "lambda (10)")
            .def_readwrite("dynamic_beta", &ObstaclePotentialSettings::dynamic_beta, "beta (2)")
            .def_readwrite("dynamic_eta", &ObstaclePotentialSettings::dynamic_eta, "eta of the dynamic term (0.5)")
            .def_readwrite("margin", &ObstaclePotentialSettings::margin, "added to half extents and radii [m]")
            .def_readwrite("box_exponents", &ObstaclePotentialSettings::box_exponents,
                           "powers 2 n_i of a box's superquadric (even, >= 2)")
            .def_readwrite("cylinder_axial_exponent", &ObstaclePotentialSettings::cylinder_axial_exponent,
                           "power along a cylinder's axis (even, >= 2)")
            .def_readwrite("enclose", &ObstaclePotentialSettings::enclose,
                           "inflate the superquadric to contain corners and rims")
            .def_readwrite("min_isopotential", &ObstaclePotentialSettings::min_isopotential, "clamp of C from below")
            .def_readwrite("max_force", &ObstaclePotentialSettings::max_force, "cap on |phi| per obstacle")
            .def_readwrite("cutoff_isopotential", &ObstaclePotentialSettings::cutoff_isopotential,
                           "obstacles with C >= this are skipped");
      });
}

void exposePotential(py::module_& m) {
  py::class_<Superquadric>(m, "Superquadric",
                           "Superquadric isopotential C(x) = sum_i (y_i / a_i)^(e_i) - 1 in an obstacle's own frame.")
      .def(py::init([](const py::object& pose, const py::object& semi_axes, const py::object& exponents) {
             const Eigen::VectorXd e = vectorArg(exponents, 3, "exponents");
             Eigen::Vector3i ei;
             for (int i = 0; i < 3; ++i) {
               if (e[i] != std::round(e[i])) throw std::invalid_argument("exponents: expected integers");
               ei[i] = static_cast<int>(e[i]);
             }
             return Superquadric(poseArg(pose, "pose"), pointArg(semi_axes, "semi_axes"), ei);
           }),
           py::arg("pose"), py::arg("semi_axes"), py::arg("exponents"))
      .def_property_readonly("pose", [](const Superquadric& s) { return poseToMatrix(s.pose()); })
      .def_property_readonly("semi_axes", [](const Superquadric& s) { return Eigen::Vector3d(s.semiAxes()); })
      .def_property_readonly("exponents", [](const Superquadric& s) { return Eigen::Vector3i(s.exponents()); })
      .def(
          "value",
          [](const Superquadric& s, const py::object& points) {
            const std::vector<Eigen::Vector3d> p = pointsArg(points, "points");
            py::array_t<double> out(static_cast<py::ssize_t>(p.size()));
            for (size_t i = 0; i < p.size(); ++i) out.mutable_data()[i] = s.value(p[i]);
            return out;
          },
          py::arg("points"), "C at world points (m, 3) -> (m,): < 0 inside, 0 on the surface, > 0 outside.")
      .def(
          "gradient",
          [](const Superquadric& s, const py::object& point) {
            Eigen::Vector3d g;
            s.value(pointArg(point, "point"), g);
            return g;
          },
          py::arg("point"), "grad C (3,) at a world point (3,).")
      .def("__repr__", [](const Superquadric& s) {
        const auto& a = s.semiAxes();
        const auto& e = s.exponents();
        return "Superquadric(semi_axes=(" + std::to_string(a[0]) + ", " + std::to_string(a[1]) + ", " +
               std::to_string(a[2]) + "), exponents=(" + std::to_string(e[0]) + ", " + std::to_string(e[1]) + ", " +
               std::to_string(e[2]) + "))";
      });

  py::class_<ObstaclePotential>(
      m, "ObstaclePotential",
      "The potential field of a scene's boxes, cylinders and spheres: static and dynamic superquadric potentials\n"
      "(Ginesi et al., ICAR 2019 and JIRS 2021), evaluated in each obstacle's own frame.\n\n"
      "Parameters\n----------\nobstacles : CollisionWorld or list, optional\n"
      "    a CollisionWorld's obstacles, or items (type, size, pose) with type 'box' (size: full extents (3,)),\n"
      "    'cylinder' (size: (radius, length), axis local z) or 'sphere' (size: radius), or (CollisionShape,\n"
      "    pose); pose (4, 4) in the world, the shape's origin applied after it.\n"
      "settings : ObstaclePotentialSettings, optional")
      .def(py::init([](const py::object& obstacles, const py::object& settings) {
             ObstaclePotential p(settings.is_none() ? ObstaclePotentialSettings{}
                                                    : settings.cast<ObstaclePotentialSettings>());
             if (!obstacles.is_none()) addObstacles(p, obstacles);
             return p;
           }),
           py::arg("obstacles") = py::none(), py::arg("settings") = py::none())
      .def(
          "add",
          [](ObstaclePotential& p, const py::object& type, const py::object& size, const py::object& pose) {
            p.add(shapeArg(type, size, py::none(), "obstacle"), poseArg(pose, "pose"));
          },
          py::arg("type"), py::arg("size"), py::arg("pose"), "Fit and add one obstacle.")
      .def_property_readonly("settings", &ObstaclePotential::settings)
      .def_property_readonly("superquadrics", &ObstaclePotential::superquadrics)
      .def("__len__", &ObstaclePotential::size)
      .def(
          "isopotential",
          [](const ObstaclePotential& p, const py::object& points) {
            const std::vector<Eigen::Vector3d> x = pointsArg(points, "points");
            Eigen::MatrixXd out(x.size(), p.size());
            for (size_t i = 0; i < x.size(); ++i) {
              for (size_t j = 0; j < p.size(); ++j) out(i, j) = p.superquadrics()[j].value(x[i]);
            }
            return out;
          },
          py::arg("points"), "C of every obstacle at world points (m, 3) -> (m, obstacles).")
      .def(
          "min_isopotential",
          [](const ObstaclePotential& p, const py::object& points) {
            const std::vector<Eigen::Vector3d> x = pointsArg(points, "points");
            py::array_t<double> out(static_cast<py::ssize_t>(x.size()));
            for (size_t i = 0; i < x.size(); ++i) out.mutable_data()[i] = p.minIsopotential(x[i]);
            return out;
          },
          py::arg("points"), "Smallest C over the obstacles at points (m, 3) -> (m,).")
      .def(
          "static_potential",
          [](const ObstaclePotential& p, const py::object& x) { return p.staticPotential(pointArg(x, "x")); },
          py::arg("x"), "U_S = sum A exp(-eta C) / C at a point (3,) outside every obstacle.")
      .def(
          "static_force",
          [](const ObstaclePotential& p, const py::object& x) { return p.staticForce(pointArg(x, "x")); }, py::arg("x"),
          "-grad U_S (3,), unclamped.")
      .def(
          "dynamic_potential",
          [](const ObstaclePotential& p, const py::object& x, const py::object& v) {
            return p.dynamicPotential(pointArg(x, "x"), pointArg(v, "v"));
          },
          py::arg("x"), py::arg("v"), "U_D = sum lambda (-cos theta)^beta |v| / C^eta (only toward an obstacle).")
      .def(
          "dynamic_force",
          [](const ObstaclePotential& p, const py::object& x, const py::object& v) {
            return p.dynamicForce(pointArg(x, "x"), pointArg(v, "v"));
          },
          py::arg("x"), py::arg("v"), "-grad_x U_D (3,) at fixed velocity, unclamped.")
      .def(
          "force",
          [](const ObstaclePotential& p, const py::object& x, const py::object& v) {
            return p.force(pointArg(x, "x"), pointArg(v, "v"));
          },
          py::arg("x"), py::arg("v"), "What a rollout applies: static + dynamic with cutoff, clamp and cap (3,).")
      .def("__repr__",
           [](const ObstaclePotential& p) { return "ObstaclePotential(" + std::to_string(p.size()) + " obstacles)"; });
}

py::tuple timesAndPoses(const DmpRollout& r) { return py::make_tuple(timesToArray(r.times), posesToArray(r.poses)); }

void exposeDmp(py::module_& m) {
  py::class_<DmpRollout>(m, "DmpRollout", "One rollout: times, poses, quaternions and velocities at every step.")
      .def_property_readonly(
          "times", [](const DmpRollout& r) { return timesToArray(r.times); }, "(m,) [s]")
      .def_property_readonly(
          "poses", [](const DmpRollout& r) { return posesToArray(r.poses); }, "(m, 4, 4)")
      .def_property_readonly(
          "quaternions",
          [](const DmpRollout& r) {
            py::array_t<double> out({static_cast<py::ssize_t>(r.size()), py::ssize_t{4}});
            auto view = out.mutable_unchecked<2>();
            for (size_t i = 0; i < r.size(); ++i) {
              for (int c = 0; c < 4; ++c) view(i, c) = r.orientations[i].coeffs()[c];
            }
            return out;
          },
          "(m, 4) unit, sign-continuous, ordered (qx, qy, qz, qw)")
      .def_property_readonly(
          "linear_velocities", [](const DmpRollout& r) { return vectorsToArray(r.linear_velocities); }, "(m, 3) [m/s]")
      .def_property_readonly(
          "angular_velocities", [](const DmpRollout& r) { return vectorsToArray(r.angular_velocities); },
          "(m, 3) in the world [rad/s]")
      .def("__len__", &DmpRollout::size)
      .def("__repr__", [](const DmpRollout& r) {
        return "DmpRollout(" + std::to_string(r.size()) + " steps, " +
               std::to_string(r.times.empty() ? 0.0 : r.times.back()) + " s)";
      });

  py::class_<CartesianDmp>(
      m, "CartesianDmp",
      "Obstacle-aware Cartesian DMP learned from one demonstration.\n\n"
      "Position: tau dv/dt = K (g - x) - D v - K (g - x0) s + K S f(s) + phi (Park 2008, Hoffmann 2009), with the\n"
      "DMP++ rotation-dilatation S (Ginesi 2021) and volumetric obstacle forces phi; orientation: unit\n"
      "quaternions in angular-velocity form (Ude et al. 2014). Usage: imitate(t, poses); configure(start, goal);\n"
      "t, poses = rollout(obstacles, control_points).\n\n"
      "Parameters\n----------\nsettings : DmpSettings, optional")
      .def(py::init([](const py::object& settings) {
             return CartesianDmp(settings.is_none() ? DmpSettings{} : settings.cast<DmpSettings>());
           }),
           py::arg("settings") = py::none())
      .def(
          "imitate",
          [](CartesianDmp& d, const py::object& t, const py::object& poses) {
            const Eigen::VectorXd times = vectorArg(t, -1, "t");
            const std::vector<Pose> p = posesArg(poses, "poses");
            const std::vector<double> tv(times.data(), times.data() + times.size());
            py::gil_scoped_release release;
            d.imitate(tv, p);
          },
          py::arg("t"), py::arg("poses"),
          "Learn from a demonstration.\n\nParameters\n----------\nt : array, shape (n,)\n"
          "    strictly increasing times [s], n >= 3\nposes : array, shape (n, 4, 4)\n    tool poses")
      .def(
          "configure",
          [](CartesianDmp& d, const py::object& start, const py::object& goal) {
            d.configure(poseArg(start, "start"), poseArg(goal, "goal"));
          },
          py::kw_only(), py::arg("start"), py::arg("goal"),
          "Set the boundary poses (4, 4) of later rollouts. Raises ValueError when the goal position equals the\n"
          "start position while the demonstration moved and the generalisation needs a direction.")
      .def(
          "rollout",
          [](const CartesianDmp& d, const py::object& obstacles, const py::object& control_points,
             const py::object& potential_settings) {
            const auto potential = potentialArg(obstacles, potential_settings);
            const std::vector<Eigen::Vector3d> points =
                control_points.is_none() ? std::vector<Eigen::Vector3d>{} : pointsArg(control_points, "control_points");
            DmpRollout r;
            {
              py::gil_scoped_release release;
              d.rollout(potential.get(), points, r);
            }
            return timesAndPoses(r);
          },
          py::arg("obstacles") = py::none(), py::arg("control_points") = py::none(), py::kw_only(),
          py::arg("potential_settings") = py::none(),
          "Roll out from the configured start to the goal.\n\nParameters\n----------\n"
          "obstacles : ObstaclePotential, CollisionWorld or list of (type, size, pose) / (CollisionShape, pose)\n"
          "control_points : array, shape (k, 3), optional\n    offsets in the tool frame pushed away from the "
          "obstacles (default: the tool origin)\npotential_settings : ObstaclePotentialSettings, optional\n"
          "    for a list of obstacles\n\nReturns\n-------\nt : array, shape (m,)\nposes : array, shape (m, 4, 4)")
      .def(
          "rollout_detailed",
          [](const CartesianDmp& d, const py::object& obstacles, const py::object& control_points,
             const py::object& potential_settings) {
            const auto potential = potentialArg(obstacles, potential_settings);
            const std::vector<Eigen::Vector3d> points =
                control_points.is_none() ? std::vector<Eigen::Vector3d>{} : pointsArg(control_points, "control_points");
            DmpRollout r;
            {
              py::gil_scoped_release release;
              d.rollout(potential.get(), points, r);
            }
            return r;
          },
          py::arg("obstacles") = py::none(), py::arg("control_points") = py::none(), py::kw_only(),
          py::arg("potential_settings") = py::none(), "As rollout(), returning a DmpRollout with velocities.")
      .def(
          "template_rollout",
          [](const CartesianDmp& d) {
            DmpRollout r;
            {
              py::gil_scoped_release release;
              r = d.templateRollout();
            }
            return timesAndPoses(r);
          },
          "The template motion used for scoring: the demonstration's own boundary poses, no obstacles -> (t, poses).")
      .def("forcing", &CartesianDmp::forcing, py::arg("s"), "Forcing term f(s) (6,): position then orientation.")
      .def_property_readonly("trained", &CartesianDmp::trained)
      .def_property_readonly("settings", &CartesianDmp::settings)
      .def_property_readonly("tau", &CartesianDmp::tau, "execution time [s]")
      .def_property_readonly("dt", &CartesianDmp::dt, "rollout step [s]")
      .def_property_readonly("steps", &CartesianDmp::steps, "rollout steps (a rollout has steps + 1 points)")
      .def_property_readonly("start", [](const CartesianDmp& d) { return poseToMatrix(d.start()); })
      .def_property_readonly("goal", [](const CartesianDmp& d) { return poseToMatrix(d.goal()); })
      .def_property_readonly("demonstration_start",
                             [](const CartesianDmp& d) { return poseToMatrix(d.demonstrationStart()); })
      .def_property_readonly("demonstration_goal",
                             [](const CartesianDmp& d) { return poseToMatrix(d.demonstrationGoal()); })
      .def_property_readonly(
          "forcing_map", [](const CartesianDmp& d) { return Eigen::Matrix3d(d.forcingMap()); },
          "S (3, 3) for the configured start and goal")
      .def_property_readonly(
          "weights", [](const CartesianDmp& d) { return Eigen::MatrixXd(d.weights()); }, "(n_basis, 6)")
      .def("__repr__", [](const CartesianDmp& d) {
        if (!d.trained()) return std::string("CartesianDmp(untrained)");
        return "CartesianDmp(tau=" + std::to_string(d.tau()) + ", dt=" + std::to_string(d.dt()) +
               ", steps=" + std::to_string(d.steps()) + ")";
      });

  m.def(
      "forcing_map",
      [](const py::object& learned, const py::object& target, Generalisation mode, double min_extent) {
        Eigen::Matrix3d map, rotation;
        if (!forcingMap(pointArg(learned, "learned"), pointArg(target, "target"), mode, min_extent, map, rotation)) {
          throw std::invalid_argument(
              "forcing_map: target is shorter than min_extent while learned is not; a "
              "rotation-dilatation needs a direction");
        }
        return py::make_tuple(map, rotation);
      },
      py::arg("learned"), py::arg("target"), py::arg("generalisation") = Generalisation::RotationDilatation,
      py::arg("min_extent") = 1e-3, "The DMP++ map S (3, 3) and its rotation R taking learned (3,) onto target (3,).");
}

void exposeInstructionSet(py::module_& m) {
  m.def(
      "instruction_set", [] { return std::string(toString(activeInstructionSet())); },
      "The instruction set the vectorised kernels run on now: 'scalar', 'avx2' or 'avx512' (see CMAPLAN_SIMD).");
  m.def(
      "supported_instruction_set", [] { return std::string(toString(supportedInstructionSet())); },
      "The widest instruction set this CPU and build support.");
  m.def(
      "set_instruction_set",
      [](const std::string& name) { return std::string(toString(setInstructionSet(parseInstructionSet(name)))); },
      py::arg("name"),
      "Run the kernels on 'scalar', 'avx2' or 'avx512' (at most what the CPU has); returns the set in use.");
}

}  // namespace

void exposeMovementPrimitives(py::module_& m) {
  exposeInstructionSet(m);
  exposeSettings(m);
  exposePotential(m);
  exposeDmp(m);
}

}  // namespace cmaplan::python
