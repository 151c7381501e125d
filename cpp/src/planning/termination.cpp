#include "cmaplan/planning/termination.hpp"

#include <algorithm>
#include <utility>

namespace cmaplan {

Termination::Termination(double time_limit, long max_iterations, std::function<bool()> stop_requested, int poll_every)
    : time_limit_(time_limit),
      max_iterations_(max_iterations),
      stop_requested_(std::move(stop_requested)),
      poll_every_(std::max(1, poll_every)) {}

bool Termination::operator()(long iterations) {
  if (reason_ != StopReason::None) return true;
  if (max_iterations_ > 0 && iterations >= max_iterations_) {
    reason_ = StopReason::IterationLimit;
  } else if (time_limit_ > 0 && elapsed() >= time_limit_) {
    reason_ = StopReason::TimeLimit;
  } else if (stop_requested_ && checks_++ % poll_every_ == poll_every_ - 1 && stop_requested_()) {
    // Asked once per poll: the Python callback raises KeyboardInterrupt the first time it says yes.
    reason_ = StopReason::Requested;
  }
  return reason_ != StopReason::None;
}

double Termination::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

}  // namespace cmaplan
