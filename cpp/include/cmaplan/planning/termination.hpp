#pragma once
// When a planner stops (OMPL's PlannerTerminationCondition, reduced to what the planners here need):
// a wall-clock limit, an iteration limit and a request from outside (Ctrl-C), checked in one place.

#include <chrono>
#include <functional>

namespace cmaplan {

enum class StopReason { None, TimeLimit, IterationLimit, Requested };

class Termination {
 public:
  /// `time_limit` [s] and `max_iterations`: <= 0 for none. `stop_requested`, when given, is asked on
  /// every `poll_every`-th check (the Python callback takes the GIL to look for a signal).
  Termination(double time_limit, long max_iterations, std::function<bool()> stop_requested = {},
              int poll_every = 16);

  /// Whether to stop before the next step, `iterations` steps done; remembers why.
  bool operator()(long iterations = 0);
  StopReason reason() const { return reason_; }
  /// Seconds since construction.
  double elapsed() const;

 private:
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  double time_limit_;
  long max_iterations_;
  std::function<bool()> stop_requested_;
  int poll_every_;
  long checks_ = 0;
  StopReason reason_ = StopReason::None;
};

}  // namespace cmaplan
