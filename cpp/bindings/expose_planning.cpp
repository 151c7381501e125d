// Python bindings: scoring, the transition sampler's problem, the hybrid planner and the DMP baseline.

#include <cmath>
#include <csignal>
#include <tuple>

#include "bindings.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/planning/dmp_baseline.hpp"
#include "cmaplan/planning/hybrid_planner.hpp"
#include "cmaplan/planning/planner.hpp"

namespace cmaplan::python {
namespace {

/// [(first, second, count), ...], the most frequent first.
py::list contactCounts(const ContactCounts& counts) {
  py::list out;
  for (const ContactCount& c : rankedContacts(counts)) out.append(py::make_tuple(c.first, c.second, c.count));
  return out;
}

py::dict statsDict(const PlanStats& s) {
  py::dict d;
  d["iterations"] = s.iterations;
  d["tree_nodes"] = s.tree_nodes;
  d["goal_biased"] = s.goal_biased;
  d["promotions"] = s.promotions;
  d["penalties"] = s.penalties;
  d["weight_resets"] = s.weight_resets;
  d["transition_tree_nodes"] = s.transition_tree_nodes;
  d["connected"] = s.connected;
  const TransitionSamplerStats& t = s.sampler;
  d["rollouts_tried"] = t.rolloutsTried();
  d["rollouts_accepted"] = t.rollouts_accepted;
  d["transition_draws"] = t.transition_draws;
  d["transition_no_ik"] = t.transition_no_ik;
  d["transition_in_collision"] = t.transition_in_collision;
  d["transition_tool_in_collision"] = t.transition_tool_in_collision;
  d["transition_other_solutions"] = t.transition_other_solutions;
  d["transition_self_motion"] = t.transition_self_motion;
  d["transition_out_of_reach"] = t.transition_out_of_reach;
  d["rollouts_invalid"] = t.rollouts_invalid;
  d["rollouts_spilling"] = t.rollouts_spilling;
  d["rollouts_goal_missed"] = t.rollouts_goal_missed;
  d["rollouts_below_threshold"] = t.rollouts_below_threshold;
  d["rollouts_undelivered"] = t.rollouts_undelivered;
  d["rollouts_undelivered_traced"] = t.rollouts_undelivered_traced;
  d["rollouts_invalid_pretrace"] = t.rollouts_invalid_pretrace;
  d["region_relaxations"] = t.region_relaxations;
  d["similarity_reference"] = t.similarity_reference;
  d["start_contacts"] = contactCounts(t.start_contacts);
  d["trace_contacts"] = contactCounts(t.trace_contacts);
  d["rollouts_per_scale"] = t.rollouts_per_scale;
  d["traced_per_scale"] = t.traced_per_scale;
  d["sampling_seconds"] = s.sampling_seconds;
  d["tree_seconds"] = s.tree_seconds;
  d["total_seconds"] = s.total_seconds;
  return d;
}

/// Runs a planner without the GIL, polling for Ctrl-C; a KeyboardInterrupt ends it and is raised.
PlanResult interruptible(const std::function<PlanResult(const std::function<bool()>&)>& run) {
  PlanResult result;
  {
    py::gil_scoped_release release;
    result = run([] {
      py::gil_scoped_acquire acquire;
      return PyErr_CheckSignals() != 0;
    });
  }
  if (result.status == PlanStatus::Interrupted && PyErr_Occurred()) throw py::error_already_set();
  return result;
}

void exposeScoring(py::module_& m) {
  py::enum_<ScoreForm>(m, "ScoreForm", "The paper's weighted sum, or the form the authors' code computed.")
      .value("PAPER", ScoreForm::Paper)
      .value("AUTHORS_CODE", ScoreForm::AuthorsCode);
  bindSettings<ScoreSettings>(m, "ScoreSettings", "Weights and threshold of W = w1/D + w2/c_dis + w3 c_comp.",
                              [](auto& c) {
                                c.def_readwrite("form", &ScoreSettings::form)
                                    .def_readwrite("w1", &ScoreSettings::w1)
                                    .def_readwrite("w2", &ScoreSettings::w2)
                                    .def_readwrite("w3", &ScoreSettings::w3)
                                    .def_readwrite("gamma", &ScoreSettings::gamma)
                                    .def_readwrite("min_completion", &ScoreSettings::min_completion)
                                    .def_readwrite("min_distance", &ScoreSettings::min_distance)
                                    .def_readwrite("min_jump", &ScoreSettings::min_jump)
                                    .def_readwrite("reference_distance", &ScoreSettings::reference_distance,
                                                   "D's unit: W takes w1 * reference_distance / D")
                                    .def_readwrite("similarity", &ScoreSettings::similarity);
                              });
  py::class_<ScoreParts>(m, "ScoreParts")
      .def_readonly("dtw", &ScoreParts::dtw)
      .def_readonly("discontinuity", &ScoreParts::discontinuity)
      .def_readonly("completion", &ScoreParts::completion)
      .def_readonly("score", &ScoreParts::score)
      .def_readonly("accepted", &ScoreParts::accepted)
      .def("__repr__", [](const ScoreParts& p) {
        return "ScoreParts(dtw=" + std::to_string(p.dtw) + ", discontinuity=" + std::to_string(p.discontinuity) +
               ", completion=" + std::to_string(p.completion) + ", score=" + std::to_string(p.score) +
               ", accepted=" + (p.accepted ? "True" : "False") + ")";
      });
  m.def("combine_score", &combineScore, py::arg("dtw"), py::arg("discontinuity"), py::arg("completion"),
        py::arg("settings") = ScoreSettings{}, "W from D, c_dis and c_comp.");
  m.def(
      "score_rollout",
      [](const py::object& rollout, const py::object& goal, const py::object& template_poses,
         const py::object& template_goal, double completion, double max_jump, const ScoreSettings& settings) {
        IkTrace trace;
        trace.completion = completion;
        trace.max_jump = max_jump;
        return scoreRollout(posesArg(rollout, "rollout"), poseArg(goal, "goal"), posesArg(template_poses, "template"),
                            poseArg(template_goal, "template_goal"), trace, settings);
      },
      py::arg("rollout"), py::arg("goal"), py::arg("template"), py::arg("template_goal"), py::arg("completion"),
      py::arg("max_jump"), py::arg("settings") = ScoreSettings{},
      "Score the executed poses (m, 4, 4) of a rollout against the template motion.");
}

void exposeProblem(py::module_& m) {
  bindSettings<DeliveryRule>(
      m, "DeliveryRule", "What the executed part of a DMP motion must do for the action to be delivered.", [](auto& c) {
        c.def_readwrite("min_tilt", &DeliveryRule::min_tilt, "[rad]; 0: none")
            .def_readwrite("lift_height", &DeliveryRule::lift_height, "[m] world z; -inf: none")
            .def_readwrite("lift_point", &DeliveryRule::lift_point, "tool frame [m]")
            .def_readwrite("lift_max_tilt", &DeliveryRule::lift_max_tilt, "[rad]")
            .def_readwrite("dip_height", &DeliveryRule::dip_height, "[m] world z; -inf: none")
            .def_readwrite("dip_point", &DeliveryRule::dip_point, "tool frame [m]")
            .def_readwrite("dip_centre", &DeliveryRule::dip_centre, "world [m]")
            .def_readwrite("dip_radius", &DeliveryRule::dip_radius, "[m]")
            .def_readwrite("dip_length", &DeliveryRule::dip_length, "[m] the drag down there; 0: one pose")
            .def_readwrite("over_opening", &DeliveryRule::over_opening)
            .def_readwrite("rim_centre", &DeliveryRule::rim_centre, "tool frame [m]")
            .def_readwrite("rim_radius", &DeliveryRule::rim_radius, "[m]")
            .def_readwrite("opening_centre", &DeliveryRule::opening_centre, "world [m]")
            .def_readwrite("opening_radius", &DeliveryRule::opening_radius, "[m]")
            .def_readwrite("roll_length", &DeliveryRule::roll_length, "[m]; 0: the content is not thrown")
            .def_readwrite("landing_radius", &DeliveryRule::landing_radius, "[m]");
      });
  m.def(
      "content_landing",
      [](const DeliveryRule& rule, const py::object& upright_axis, const py::object& pose) {
        return Eigen::Vector3d(contentLanding(rule, vectorArg(upright_axis, 3, "upright_axis"), poseArg(pose, "pose")));
      },
      py::arg("rule"), py::arg("upright_axis"), py::arg("pose"),
      "Where content leaving the tool at a pose (4, 4) meets the plane of the rule's opening.");
  m.def(
      "dip_travel",
      [](const DeliveryRule& rule, const py::object& upright_axis, const py::object& poses) {
        return dipTravel(rule, vectorArg(upright_axis, 3, "upright_axis"), posesArg(poses, "poses"));
      },
      py::arg("rule"), py::arg("upright_axis"), py::arg("poses"),
      "How far tool poses (m, 4, 4) drag the rule's dip point under its content before they lift [m].");
  m.def(
      "delivery_failure",
      [](const DeliveryRule& rule, const py::object& upright_axis, double spill_tilt, const py::object& poses) {
        return deliveryFailure(rule, vectorArg(upright_axis, 3, "upright_axis"), spill_tilt, posesArg(poses, "poses"));
      },
      py::arg("rule"), py::arg("upright_axis"), py::arg("spill_tilt"), py::arg("poses"),
      "Why executed tool poses (m, 4, 4) do not deliver the action under a rule; empty when they do.");
  py::class_<MotorActionProblem>(m, "MotorActionProblem",
                                 "A complex motor action to plan: robot holding its tool, scene, DMP, regions.")
      .def(py::init([](const RobotModel& robot, const CollisionWorld& world, const ObstaclePotential& potential,
                       const py::object& control_points, const CartesianDmp& dmp, const TaskSpaceRegion& transition,
                       const TaskSpaceRegion& goal, const py::object& start, const py::object& upright_axis,
                       double spill_radius, double spill_tilt, double goal_approach_offset,
                       const py::object& heading_axis, double goal_lateral_offset, double goal_lean_angle,
                       const DeliveryRule& delivery, const std::optional<CollisionWorld>& clearance_world,
                       const std::optional<CollisionWorld>& trace_clearance_world) {
             MotorActionProblem p{robot,
                                  world,
                                  potential,
                                  pointsArg(control_points, "control_points"),
                                  dmp,
                                  transition,
                                  goal,
                                  vectorArg(start, robot.dof(), "start"),
                                  vectorArg(upright_axis, 3, "upright_axis")};
             p.spill_radius = spill_radius;
             p.spill_tilt = spill_tilt;
             p.goal_approach_offset = goal_approach_offset;
             p.goal_lateral_offset = goal_lateral_offset;
             p.goal_lean_angle = goal_lean_angle;
             p.delivery = delivery;
             p.clearance_world = clearance_world;
             p.trace_clearance_world = trace_clearance_world;
             if (!heading_axis.is_none()) {
               p.heading_axis = vectorArg(heading_axis, 3, "heading_axis");
               require(p.heading_axis.norm() > 1e-9, "heading_axis: expected a non-zero vector or None");
             }
             checkProblem(p);
             return p;
           }),
           py::arg("robot"), py::arg("world"), py::arg("potential"), py::arg("control_points"), py::arg("dmp"),
           py::arg("transition_region"), py::arg("goal_region"), py::arg("start"),
           py::arg("upright_axis") = Eigen::Vector3d::UnitZ(), py::arg("spill_radius") = 0.0,
           py::arg("spill_tilt") = M_PI, py::arg("goal_approach_offset") = 0.0, py::arg("heading_axis") = py::none(),
           py::arg("goal_lateral_offset") = 0.0, py::arg("goal_lean_angle") = 0.0, py::arg("delivery") = DeliveryRule{},
           py::arg("clearance_world") = py::none(), py::arg("trace_clearance_world") = py::none())
      .def_readonly("robot", &MotorActionProblem::robot)
      .def_readonly("world", &MotorActionProblem::world)
      .def_readonly("clearance_world", &MotorActionProblem::clearance_world,
                    "the world with the obstacles grown by the clearance the planned motion keeps, or None")
      .def_readonly("trace_clearance_world", &MotorActionProblem::trace_clearance_world,
                    "the world with the obstacles grown by the clearance a transition's traced motion keeps, "
                    "or None")
      .def_readonly("start", &MotorActionProblem::start)
      .def_readonly("spill_radius", &MotorActionProblem::spill_radius, "[m]")
      .def_readonly("spill_tilt", &MotorActionProblem::spill_tilt, "[rad]")
      .def_readonly("goal_approach_offset", &MotorActionProblem::goal_approach_offset, "[m]")
      .def_property_readonly(
          "heading_axis",
          [](const MotorActionProblem& p) -> py::object {
            if (p.heading_axis.isZero()) return py::none();
            return py::cast(Eigen::Vector3d(p.heading_axis));
          },
          "the tool axis turned toward the target and along the approach, or None")
      .def_readonly("upright_axis", &MotorActionProblem::upright_axis)
      .def_readonly("goal_lateral_offset", &MotorActionProblem::goal_lateral_offset, "[m]")
      .def_readonly("goal_lean_angle", &MotorActionProblem::goal_lean_angle, "[rad]")
      .def_property_readonly(
          "delivery", [](const MotorActionProblem& p) { return p.delivery; }, "a copy of the problem's DeliveryRule")
      .def_property_readonly(
          "potential", [](const MotorActionProblem& p) { return p.potential; },
          "a copy of the problem's ObstaclePotential (the field its DMP rolls out in)")
      .def_property_readonly(
          "control_points",
          [](const MotorActionProblem& p) {
            Eigen::MatrixXd points(static_cast<Eigen::Index>(p.control_points.size()), 3);
            for (size_t i = 0; i < p.control_points.size(); ++i)
              points.row(static_cast<Eigen::Index>(i)) = p.control_points[i].transpose();
            return points;
          },
          "the held object's points (k, 3) in the tool frame that the obstacles repel")
      .def_property_readonly(
          "dmp", [](const MotorActionProblem& p) { return p.dmp; }, "a copy of the problem's trained CartesianDmp")
      .def_property_readonly(
          "nominal_goal", [](const MotorActionProblem& p) { return poseToMatrix(nominalGoal(p)); },
          "the baseline's goal: the goal region's centre, aligned from the start");
  m.def(
      "aligned_goal",
      [](const MotorActionProblem& p, const py::object& start, const py::object& goal) {
        return poseToMatrix(alignedGoal(p, poseArg(start, "start"), poseArg(goal, "goal")));
      },
      py::arg("problem"), py::arg("start"), py::arg("goal"),
      "A goal-region sample (4, 4) turned to the approach from a start tool pose (4, 4), as the sampler turns it.");
}

void exposePlanner(py::module_& m) {
  bindSettings<TransitionSamplerSettings>(
      m, "TransitionSamplerSettings", "IK, tracing, scoring and region relaxation of the transition sampler.",
      [](auto& c) {
        c.def_readwrite("reach_candidates", &TransitionSamplerSettings::reach_candidates)
            .def_readwrite("prefer_clear_goal", &TransitionSamplerSettings::prefer_clear_goal,
                           "prefer region draws whose held object and hand clear the obstacles at their nominal goal")
            .def_readwrite("learn_action", &TransitionSamplerSettings::learn_action,
                           "rank region draws by how rollouts from their place about the goal fared too")
            .def_readwrite("ik_restarts", &TransitionSamplerSettings::ik_restarts)
            .def_readwrite("collision_retries", &TransitionSamplerSettings::collision_retries,
                           "more IK solutions from random seeds when the first collides")
            .def_readwrite("self_motion_steps", &TransitionSamplerSettings::self_motion_steps,
                           "then steps each way along the first solution's self-motion (0, the default: none)")
            .def_readwrite("self_motion_step", &TransitionSamplerSettings::self_motion_step,
                           "length of those steps, max-norm [rad]")
            .def_readwrite("trace", &TransitionSamplerSettings::trace)
            .def_readwrite("trace_resolution", &TransitionSamplerSettings::trace_resolution)
            .def_readwrite("trace_stride", &TransitionSamplerSettings::trace_stride)
            .def_readwrite("trace_clearance", &TransitionSamplerSettings::trace_clearance,
                           "hold a transition's traced motion to the problem's trace_clearance_world")
            .def_readwrite("trace_clearance_release", &TransitionSamplerSettings::trace_clearance_release,
                           "[rad] max-norm distance from the transition within which traced states need only "
                           "clear the world")
            .def_readwrite("pretrace_stride", &TransitionSamplerSettings::pretrace_stride,
                           "traced samples per step of the coarse trace that rejects a rollout before its trace; "
                           "0: none")
            .def_readwrite("score", &TransitionSamplerSettings::score)
            .def_readwrite("relax_after", &TransitionSamplerSettings::relax_after)
            .def_readwrite("relax_position", &TransitionSamplerSettings::relax_position)
            .def_readwrite("relax_angle", &TransitionSamplerSettings::relax_angle)
            .def_readwrite("max_relaxations", &TransitionSamplerSettings::max_relaxations)
            .def_readwrite("align_goal_yaw", &TransitionSamplerSettings::align_goal_yaw)
            .def_readwrite("goal_position_tolerance", &TransitionSamplerSettings::goal_position_tolerance, "[m]")
            .def_readwrite("goal_angle_tolerance", &TransitionSamplerSettings::goal_angle_tolerance, "[rad]")
            .def_readwrite("relative_similarity", &TransitionSamplerSettings::relative_similarity,
                           "D in units of the demonstration's own obstacle-free reproductions")
            .def_readwrite("reference_rollouts", &TransitionSamplerSettings::reference_rollouts)
            .def_readwrite(
                "ik_seed_distance", &TransitionSamplerSettings::ik_seed_distance,
                "IK from an earlier draw's solution within this tool-pose distance (m + rad / 2); 0: from the start")
            .def_readwrite("draws_ahead", &TransitionSamplerSettings::draws_ahead,
                           "draws chosen ahead of their outcomes (what the threads evaluate at once)")
            .def_readwrite("potential_scales", &TransitionSamplerSettings::potential_scales,
                           "draw i rolls out in the obstacle potential with its gains times "
                           "potential_scales[i % len]; the DMP baseline keeps the full field");
      });
  bindSettings<HybridPlannerSettings>(
      m, "HybridPlannerSettings", "Limits, tree and heap parameters of the hybrid planner.", [](auto& c) {
        c.def_readwrite("time_limit", &HybridPlannerSettings::time_limit, "[s]; <= 0: none")
            .def_readwrite("max_iterations", &HybridPlannerSettings::max_iterations, "<= 0: none")
            .def_readwrite("goal_bias", &HybridPlannerSettings::goal_bias)
            .def_readwrite("weighted_goal_bias", &HybridPlannerSettings::weighted_goal_bias,
                           "scale the bias by the top transition's weight / 0.5 (at most 1)")
            .def_readwrite("range", &HybridPlannerSettings::range, "tree step [rad]")
            .def_readwrite("goal_threshold", &HybridPlannerSettings::goal_threshold)
            .def_readwrite("resolution", &HybridPlannerSettings::resolution, "edge check step [rad]")
            .def_readwrite("initial_transitions", &HybridPlannerSettings::initial_transitions)
            .def_readwrite("max_initial_draws", &HybridPlannerSettings::max_initial_draws)
            .def_readwrite("sampler_draws_per_iteration", &HybridPlannerSettings::sampler_draws_per_iteration)
            .def_readwrite("sampler_period", &HybridPlannerSettings::sampler_period)
            .def_readwrite("max_heap", &HybridPlannerSettings::max_heap)
            .def_readwrite("reset_weight", &HybridPlannerSettings::reset_weight)
            .def_readwrite("constrained", &HybridPlannerSettings::constrained, "keep the upright axis vertical")
            .def_readwrite("constraint_tolerance", &HybridPlannerSettings::constraint_tolerance)
            .def_readwrite("shortcut_attempts", &HybridPlannerSettings::shortcut_attempts)
            .def_readwrite("clearance_release", &HybridPlannerSettings::clearance_release,
                           "near the start or a transition (max-norm [rad]) a planned state need not keep the "
                           "problem's clearance_world clear")
            .def_readwrite("connect_transitions", &HybridPlannerSettings::connect_transitions,
                           "grow trees from the transitions and connect the start's tree to them")
            .def_readwrite("timing", &HybridPlannerSettings::timing)
            .def_readwrite("sampler", &HybridPlannerSettings::sampler)
            .def_readwrite("threads", &HybridPlannerSettings::threads,
                           "threads that evaluate transition draws; 0: one per core (the plan is the same on any number)")
            .def_readwrite("seed", &HybridPlannerSettings::seed);
      });
  m.attr("MAX_SAMPLER_THREADS") = kMaxSamplerThreads;
  m.def("planner_threads", &plannerThreads, py::arg("settings"),
        "The threads a plan with these settings uses: settings.threads, or the machine's cores when it is 0.");

  py::enum_<PlanStatus>(m, "PlanStatus")
      .value("SOLVED", PlanStatus::Solved)
      .value("TIMEOUT", PlanStatus::Timeout)
      .value("INVALID_START", PlanStatus::InvalidStart)
      .value("NO_TRANSITION_FOUND", PlanStatus::NoTransitionFound)
      .value("DMP_FAILED", PlanStatus::DmpFailed)
      .value("INTERRUPTED", PlanStatus::Interrupted)
      .def_property_readonly("label", [](PlanStatus s) { return std::string(toString(s)); });

  py::class_<TransitionCandidate>(m, "TransitionCandidate")
      .def_readonly("q", &TransitionCandidate::q)
      .def_property_readonly("goal", [](const TransitionCandidate& c) { return poseToMatrix(c.goal); })
      .def_property_readonly("times", [](const TransitionCandidate& c) { return c.times; })
      .def_property_readonly("poses", [](const TransitionCandidate& c) { return posesToArray(c.poses); })
      .def_property_readonly("trace",
                             [](const TransitionCandidate& c) {
                               return rowsToArray(c.trace, c.q.size());
                             })
      .def_readonly("score", &TransitionCandidate::score)
      .def_readonly("undelivered", &TransitionCandidate::undelivered,
                    "why the executed motion does not deliver the action; empty when it does")
      .def_readonly("weight", &TransitionCandidate::weight)
      .def_readonly("id", &TransitionCandidate::id);

  py::class_<PlanResult>(m, "PlanResult", "Outcome of a plan: status, joint path, handover index, statistics.")
      .def_readonly("status", &PlanResult::status)
      .def_readonly("message", &PlanResult::message)
      .def_property_readonly("path",
                             [](const PlanResult& r) {
                               return rowsToArray(r.path, r.path.empty() ? 0 : static_cast<long>(r.path[0].size()));
                             })
      .def_readonly("dmp_times", &PlanResult::dmp_times)
      .def_readonly("handover", &PlanResult::handover)
      .def_readonly("trajectory", &PlanResult::trajectory, "timed plan under the robot's limits")
      .def_readonly("trajectory_handover", &PlanResult::trajectory_handover)
      .def_readonly("transition", &PlanResult::transition)
      .def_property_readonly(
          "stats", [](const PlanResult& r) { return statsDict(r.stats); },
          "The planner's counts and times: the tree's, the transition sampler's (draws and what became "
          "of them), and in start_contacts and trace_contacts the body pairs that the rejected draws met "
          "(at transitions in collision, where a collision cut a trace short), as (first, second, count), "
          "the most frequent first")
      .def_readonly("seed", &PlanResult::seed)
      .def_property_readonly("solved", &PlanResult::solved)
      .def("__repr__", [](const PlanResult& r) {
        return std::string("PlanResult(status=") + toString(r.status) + ", waypoints=" + std::to_string(r.path.size()) +
               ", handover=" + std::to_string(r.handover) + ", message='" + r.message + "')";
      });

  py::class_<HybridPlanner>(m, "HybridPlanner", "Algorithm 1 of Sobti et al. (IROS 2021).")
      .def(py::init<const MotorActionProblem&, const HybridPlannerSettings&>(), py::arg("problem"),
           py::arg("settings") = HybridPlannerSettings{}, py::keep_alive<1, 2>())
      .def_property_readonly("settings", &HybridPlanner::settings)
      .def(
          "solve",
          [](HybridPlanner& planner) {
            return interruptible([&](const std::function<bool()>& stop) { return planner.solve(stop); });
          },
          "Plan; Ctrl-C stops the search and raises KeyboardInterrupt.");

  m.def(
      "planners",
      [] {
        std::vector<std::tuple<std::string, std::string, std::string, bool>> out;
        for (const PlannerEntry& e : planners()) out.emplace_back(e.name, e.label, e.description, e.executes_failures);
        return out;
      },
      "The planners as (name, label, description, executes_failures), in the order reports list them; "
      "executes_failures: its failed plans are executed as far as they go (the DMP baseline's).");
  m.def(
      "plan",
      [](const std::string& name, const MotorActionProblem& problem, const HybridPlannerSettings& settings) {
        const PlannerEntry& entry = findPlanner(name);
        return interruptible([&](const std::function<bool()>& stop) { return entry.plan(problem, settings, stop); });
      },
      py::arg("planner"), py::arg("problem"), py::arg("settings") = HybridPlannerSettings{},
      "Plan with the planner of that name; Ctrl-C stops the search and raises KeyboardInterrupt.");

  m.def("promoted_weight", &promotedWeight, py::arg("w"), "w <- min(1, w / (1 - w))");
  m.def("penalised_weight", &penalisedWeight, py::arg("w"), "w <- w / (w + 1)");
  m.def(
      "plan_dmp_baseline",
      [](const MotorActionProblem& problem, const TransitionSamplerSettings& settings, std::uint64_t seed,
         const TimingSettings& timing) {
        py::gil_scoped_release release;
        return planDmpBaseline(problem, settings, seed, timing);
      },
      py::arg("problem"), py::arg("settings") = TransitionSamplerSettings{}, py::arg("seed") = 0,
      py::arg("timing") = TimingSettings{},
      "The obstacle-aware DMP from the start to the nominal goal, traced by IK and scored.");
}

}  // namespace

void exposePlanning(py::module_& m) {
  exposeScoring(m);
  exposeProblem(m);
  exposePlanner(m);
}

}  // namespace cmaplan::python
