// Python bindings: CollisionShape, CollisionSettings, CollisionWorld.

#include <algorithm>
#include <map>
#include <sstream>
#include <tuple>

#include "bindings.hpp"
#include "cmaplan/collision/collision_world.hpp"

namespace cmaplan::python {
namespace {

const char* typeName(CollisionShape::Type t) {
  switch (t) {
    case CollisionShape::Type::Box:
      return "box";
    case CollisionShape::Type::Cylinder:
      return "cylinder";
    case CollisionShape::Type::Sphere:
      return "sphere";
    case CollisionShape::Type::Mesh:
      return "mesh";
  }
  return "?";
}

Pose optionalPose(const py::object& pose, const char* what) {
  return pose.is_none() ? Pose::Identity() : poseArg(pose, what);
}

CollisionShape makeShape(CollisionShape::Type type, const Eigen::Vector3d& size, const py::object& origin) {
  CollisionShape s;
  s.type = type;
  s.size = size;
  s.origin = optionalPose(origin, "origin");
  return s;
}

CollisionShape box(const py::object& size, const py::object& origin) {
  return makeShape(CollisionShape::Type::Box, vectorArg(size, 3, "size"), origin);
}
CollisionShape cylinder(double radius, double length, const py::object& origin) {
  return makeShape(CollisionShape::Type::Cylinder, Eigen::Vector3d(radius, length, 0), origin);
}
CollisionShape sphere(double radius, const py::object& origin) {
  return makeShape(CollisionShape::Type::Sphere, Eigen::Vector3d(radius, 0, 0), origin);
}

/// A dict such as {"type": "cylinder", "radius": 0.04, "length": 0.1, "origin": T}, read by shapeArg;
/// unknown keys are errors.
CollisionShape shapeFromDict(const py::dict& d, const std::string& what) {
  std::map<std::string, py::object> fields;
  for (auto item : d) fields[py::str(item.first)] = py::reinterpret_borrow<py::object>(item.second);
  auto take = [&](const char* key) -> py::object {
    const auto it = fields.find(key);
    if (it == fields.end()) throw std::invalid_argument(what + ": expected a key '" + key + "'");
    py::object v = it->second;
    fields.erase(it);
    return v;
  };
  const py::object type = take("type");
  const std::string name = py::str(type);
  const py::object origin = fields.count("origin") ? take("origin") : py::none();
  py::object size = py::none();
  if (name == "box") {
    size = take("size");
  } else if (name == "cylinder") {
    const py::object radius = take("radius");
    size = py::make_tuple(radius, take("length"));
  } else if (name == "sphere") {
    size = py::make_tuple(take("radius"));
  }
  const CollisionShape shape = shapeArg(type, size, origin, what);
  if (!fields.empty()) {
    throw std::invalid_argument(what + ": unknown key '" + fields.begin()->first + "' for a " + name +
                                " (expected type, " +
                                (name == "box"      ? "size"
                                 : name == "sphere" ? "radius"
                                                    : "radius, length") +
                                ", origin)");
  }
  return shape;
}

std::vector<CollisionShape> shapesArg(const py::iterable& shapes) {
  std::vector<CollisionShape> out;
  for (auto item : shapes) {
    const std::string what = "shapes[" + std::to_string(out.size()) + "]";
    if (py::isinstance<CollisionShape>(item)) {
      out.push_back(item.cast<CollisionShape>());
    } else if (py::isinstance<py::dict>(item)) {
      out.push_back(shapeFromDict(item.cast<py::dict>(), what));
    } else {
      throw std::invalid_argument(what + ": expected a CollisionShape or a dict, got " +
                                  std::string(py::str(py::type::of(item).attr("__name__"))));
    }
  }
  return out;
}

void exposeShape(py::module_& m) {
  py::class_<CollisionShape>(m, "CollisionShape",
                             "A collision primitive: box (full extents), cylinder (radius, length along its z)\n"
                             "or sphere (radius), placed by a 4x4 `origin` in the frame that carries it.\n\n"
                             "Build one with CollisionShape.box / .cylinder / .sphere.")
      .def_static("box", &box, py::arg("size"), py::arg("origin") = py::none(),
                  "A box with full extents size (3,) [m], centred on origin (4x4, default identity).")
      .def_static("cylinder", &cylinder, py::arg("radius"), py::arg("length"), py::arg("origin") = py::none(),
                  "A cylinder of radius and length [m] along origin's z axis, centred on origin.")
      .def_static("sphere", &sphere, py::arg("radius"), py::arg("origin") = py::none(),
                  "A sphere of radius [m] centred on origin.")
      .def_property_readonly(
          "type", [](const CollisionShape& s) { return typeName(s.type); }, "'box', 'cylinder', 'sphere' or 'mesh'.")
      .def_property_readonly(
          "size", [](const CollisionShape& s) { return Eigen::Vector3d(s.size); },
          "box: (x, y, z); cylinder: (radius, length, 0); sphere: (radius, 0, 0).")
      .def_property_readonly("origin", [](const CollisionShape& s) { return poseToMatrix(s.origin); })
      .def_property_readonly("mesh", [](const CollisionShape& s) { return s.mesh; })
      .def("__repr__", [](const CollisionShape& s) {
        std::ostringstream os;
        os << "CollisionShape." << typeName(s.type) << "(";
        if (s.type == CollisionShape::Type::Box) {
          os << "size=(" << s.size[0] << ", " << s.size[1] << ", " << s.size[2] << ")";
        } else if (s.type == CollisionShape::Type::Cylinder) {
          os << "radius=" << s.size[0] << ", length=" << s.size[1];
        } else if (s.type == CollisionShape::Type::Sphere) {
          os << "radius=" << s.size[0];
        } else {
          os << "mesh='" << s.mesh << "'";
        }
        const Eigen::Vector3d t = s.origin.translation();
        os << ", at=(" << t.x() << ", " << t.y() << ", " << t.z() << "))";
        return os.str();
      });
}

py::array_t<bool> areValid(const CollisionWorld& w, const py::object& qs) {
  const Eigen::MatrixXd q = matrixArg(qs, -1, w.robot().dof(), "qs");
  py::array_t<bool> out(q.rows());
  bool* data = out.mutable_data();
  {
    py::gil_scoped_release release;
    const Eigen::Matrix<bool, Eigen::Dynamic, 1> valid = w.areValid(q.transpose());
    std::copy(valid.data(), valid.data() + valid.size(), data);
  }
  return out;
}

void exposeWorld(py::module_& m) {
  bindSettings<CollisionSettings>(
      m, "CollisionSettings", "How CollisionWorld builds its default allowed-collision matrix.", [](auto& c) {
        c.def_readwrite("self_collision_samples", &CollisionSettings::self_collision_samples,
                        "random configurations that find never/always colliding link pairs, 0 to 100000")
            .def_readwrite("seed", &CollisionSettings::seed)
            .def_readwrite("default_configuration", &CollisionSettings::default_configuration,
                           "link pairs in contact here are allowed; empty: mid-range")
            .def_readwrite("sphere_model", &CollisionSettings::sphere_model,
                           "test bodies and shape pairs on covering spheres before FCL, FCL only where they touch "
                           "(same answers)");
      });

  py::class_<CheckStats>(m, "CheckStats", "Query counters of a CollisionWorld (summed over threads).")
      .def_readonly("states", &CheckStats::states, "configurations checked")
      .def_readonly("narrow_phase", &CheckStats::narrow_phase, "FCL collide/distance calls")
      .def_readonly("bound_culled", &CheckStats::bound_culled, "shape pairs decided by bounds alone")
      .def_readonly("sphere_culled", &CheckStats::sphere_culled,
                    "body-obstacle and shape pairs the sphere model found apart")
      .def_readonly("batch_decided", &CheckStats::batch_decided,
                    "states of batched checks (are_valid, is_motion_valid) that the spheres alone decided")
      .def("__repr__", [](const CheckStats& s) {
        return "CheckStats(states=" + std::to_string(s.states) + ", narrow_phase=" + std::to_string(s.narrow_phase) +
               ", bound_culled=" + std::to_string(s.bound_culled) +
               ", sphere_culled=" + std::to_string(s.sphere_culled) +
               ", batch_decided=" + std::to_string(s.batch_decided) + ")";
      });

  py::class_<CollisionWorld> cls(
      m, "CollisionWorld",
      "A robot's primitive collision geometry, objects attached to its tool frame and static obstacles,\n"
      "checked with FCL after bounding-box culling.\n\n"
      "Names are shared by robot links, attached objects and obstacles and must be unique. The default\n"
      "allowed-collision matrix allows adjacent links, links on one chain frame, and link pairs that never\n"
      "or always collide over random samples (MoveIt Setup Assistant style). Queries are thread-safe;\n"
      "are_valid and is_motion_valid release the GIL.");
  cls.def(py::init([](const RobotModel& robot, const py::object& settings) {
            return CollisionWorld(robot, settings.is_none() ? CollisionSettings{} : settings.cast<CollisionSettings>());
          }),
          py::arg("robot"), py::arg("settings") = py::none(),
          "Raises ValueError when a link has mesh collision geometry (primitives are needed).")
      .def(
          "copy", [](const CollisionWorld& w) { return CollisionWorld(w); },
          "An independent copy (obstacles, attached objects, allowed-collision matrix), without rebuilding it.")
      .def_property_readonly("robot", &CollisionWorld::robot)
      .def_property_readonly("body_names", &CollisionWorld::bodyNames, "Links, attached objects, obstacles.")
      .def_property_readonly("obstacle_names",
                             [](const CollisionWorld& w) {
                               std::vector<std::string> names;
                               for (const auto& o : w.obstacles()) names.push_back(o.name);
                               return names;
                             })
      .def_property_readonly("attached_names",
                             [](const CollisionWorld& w) {
                               std::vector<std::string> names;
                               for (const auto& a : w.attachedObjects()) names.push_back(a.name);
                               return names;
                             })
      .def(
          "add_obstacle",
          [](CollisionWorld& w, const std::string& name, const CollisionShape& shape, const py::object& pose) {
            w.addObstacle({name, shape, optionalPose(pose, "pose")});
          },
          py::arg("name"), py::arg("shape"), py::arg("pose") = py::none(),
          "Add a static obstacle: a CollisionShape placed by pose (4x4, default identity).")
      .def(
          "add_box",
          [](CollisionWorld& w, const std::string& name, const py::object& size, const py::object& pose) {
            w.addObstacle({name, box(size, py::none()), optionalPose(pose, "pose")});
          },
          py::arg("name"), py::arg("size"), py::arg("pose") = py::none(),
          "Add a box obstacle.\n\nParameters\n----------\nname : str\n    Unique among links, attached objects and "
          "obstacles.\n"
          "size : array_like, shape (3,)\n    Full extents [m].\npose : array_like, shape (4, 4), optional\n"
          "    The box's centre and axes in the world; identity by default.")
      .def(
          "add_cylinder",
          [](CollisionWorld& w, const std::string& name, double radius, double length, const py::object& pose) {
            w.addObstacle({name, cylinder(radius, length, py::none()), optionalPose(pose, "pose")});
          },
          py::arg("name"), py::arg("radius"), py::arg("length"), py::arg("pose") = py::none(),
          "Add a cylinder obstacle, axis along pose's z, centred on pose (4x4).")
      .def(
          "add_sphere",
          [](CollisionWorld& w, const std::string& name, double radius, const py::object& pose) {
            w.addObstacle({name, sphere(radius, py::none()), optionalPose(pose, "pose")});
          },
          py::arg("name"), py::arg("radius"), py::arg("pose") = py::none(), "Add a sphere obstacle centred on pose.")
      .def("remove_obstacle", &CollisionWorld::removeObstacle, py::arg("name"))
      .def("clear_obstacles", &CollisionWorld::clearObstacles)
      .def(
          "attach",
          [](CollisionWorld& w, const std::string& name, const py::iterable& shapes,
             const std::vector<std::string>& touch_links) { w.attach({name, shapesArg(shapes), touch_links}); },
          py::arg("name"), py::arg("shapes"), py::arg("touch_links") = std::vector<std::string>{},
          "Fix an object to the robot's tool frame.\n\n"
          "Parameters\n----------\n"
          "name : str\n"
          "shapes : list of CollisionShape or dict\n"
          "    Primitives with origins in the tool frame; a dict reads {'type': 'box', 'size': (3,)},\n"
          "    {'type': 'cylinder', 'radius': r, 'length': l} or {'type': 'sphere', 'radius': r}, each\n"
          "    with an optional 'origin' (4, 4).\n"
          "touch_links : list of str\n"
          "    Robot links allowed to touch the object (the hand and fingers holding it).")
      .def("detach", &CollisionWorld::detach, py::arg("name"))
      .def("detach_all", &CollisionWorld::detachAll)
      .def("allow_collision", &CollisionWorld::allowCollision, py::arg("a"), py::arg("b"),
           "Allow contact between two named bodies (links, attached objects, obstacles).")
      .def("disallow_collision", &CollisionWorld::disallowCollision, py::arg("a"), py::arg("b"))
      .def("is_collision_allowed", &CollisionWorld::isCollisionAllowed, py::arg("a"), py::arg("b"))
      .def(
          "allow_default_collisions",
          [](CollisionWorld& w, const py::object& q) {
            return w.allowDefaultCollisions(vectorArg(q, w.robot().dof(), "q"));
          },
          py::arg("q"), "Allow every link pair in contact at q; returns those pairs.")
      .def(
          "compute_never_colliding_pairs",
          [](CollisionWorld& w, int samples, std::uint64_t seed) {
            const SelfCollisionReport r = w.computeNeverCollidingPairs(samples, seed);
            py::dict out;
            out["samples"] = r.samples;
            out["never_colliding"] = r.never_colliding;
            out["always_colliding"] = r.always_colliding;
            return out;
          },
          py::arg("samples"), py::arg("seed") = 0,
          "Allow the link pairs that collide in none or all of `samples` random configurations;\n"
          "returns {'samples', 'never_colliding', 'always_colliding'} with lists of name pairs.")
      .def(
          "is_valid",
          [](const CollisionWorld& w, const py::object& q) { return w.isValid(vectorArg(q, w.robot().dof(), "q")); },
          py::arg("q"),
          "Whether q is within the joint limits and collision-free.\n\nParameters\n----------\n"
          "q : array_like, shape (dof,)\n\nReturns\n-------\nbool")
      .def(
          "attached_clear",
          [](const CollisionWorld& w, const py::object& tool_pose) {
            return w.attachedClear(poseArg(tool_pose, "tool_pose"));
          },
          py::arg("tool_pose"),
          "Whether the attached objects, with the robot's tool frame at tool_pose (4x4, world), touch no\n"
          "obstacle; the arm is not looked at (a cheap test before IK).")
      .def(
          "hand_clear",
          [](const CollisionWorld& w, const py::object& tool_pose) {
            return w.handClear(poseArg(tool_pose, "tool_pose"));
          },
          py::arg("tool_pose"),
          "attached_clear, and the links on the chain's last frame with them (the hand and its fingers): the\n"
          "bodies that the tool pose alone places.")
      .def(
          "in_collision",
          [](const CollisionWorld& w, const py::object& q) {
            return w.inCollision(vectorArg(q, w.robot().dof(), "q"));
          },
          py::arg("q"), "Any disallowed pair in contact (joint limits not looked at).")
      .def(
          "contacts",
          [](const CollisionWorld& w, const py::object& q) {
            std::vector<std::tuple<std::string, std::string>> out;
            for (const Contact& c : w.contacts(vectorArg(q, w.robot().dof(), "q"))) out.emplace_back(c.first, c.second);
            return out;
          },
          py::arg("q"),
          "Disallowed body pairs in contact at q, each once.\n\nParameters\n----------\n"
          "q : array_like, shape (dof,)\n\nReturns\n-------\nlist of (str, str)\n"
          "    (moving body, other body): a link or attached object, then an obstacle, link or attached object.")
      .def(
          "clearance",
          [](const CollisionWorld& w, const py::object& q) { return w.clearance(vectorArg(q, w.robot().dof(), "q")); },
          py::arg("q"),
          "Smallest distance [m] over the disallowed pairs; <= 0 when in contact (minus the penetration\n"
          "estimate), inf when nothing is checked.")
      .def(
          "is_motion_valid",
          [](const CollisionWorld& w, const py::object& q0, const py::object& q1, double resolution) {
            const Eigen::VectorXd a = vectorArg(q0, w.robot().dof(), "q0"), b = vectorArg(q1, w.robot().dof(), "q1");
            py::gil_scoped_release release;
            return w.isMotionValid(a, b, resolution);
          },
          py::arg("q0"), py::arg("q1"), py::arg("resolution") = 0.02,
          "Checks the straight joint-space segment at steps of at most resolution [rad] (max-norm), ends included.")
      .def("are_valid", &areValid, py::arg("qs"),
           "is_valid for a batch, the same answers, without the GIL: 8 (AVX2) or 16 (AVX-512) configurations\n"
           "at a time, one per vector lane, decided on the sphere model where it can be and exactly elsewhere.\n\n"
           "Parameters\n----------\nqs : array_like, shape (m, dof)\n\nReturns\n-------\nnumpy.ndarray of bool, shape "
           "(m,)")
      .def_property_readonly("stats", &CollisionWorld::stats)
      .def("reset_stats", &CollisionWorld::resetStats)
      .def("__repr__", [](const CollisionWorld& w) {
        return "CollisionWorld('" + w.robot().name() + "', obstacles=" + std::to_string(w.obstacles().size()) +
               ", attached=" + std::to_string(w.attachedObjects().size()) + ")";
      });
}

}  // namespace

void exposeCollision(py::module_& m) {
  exposeShape(m);
  exposeWorld(m);
}

}  // namespace cmaplan::python
