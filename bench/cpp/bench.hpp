#pragma once
// The cmaplan-bench command registry and the helpers every subcommand shares: option parsing,
// robot selection, timing statistics and one-line JSON output.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cmaplan/robot/robot_model.hpp"

namespace cmaplan::bench {

/// Parsed `--key value` options (flags without a value are "1").
class Args {
 public:
  Args(int argc, char** argv, int first);
  std::string get(const std::string& key, const std::string& fallback) const;
  long getInt(const std::string& key, long fallback) const;
  double getDouble(const std::string& key, double fallback) const;
  bool flag(const std::string& key) const;
  /// Throws when an option was given that no subcommand read (catches typos like --sample).
  void rejectUnused() const;

 private:
  std::map<std::string, std::string> values_;
  mutable std::map<std::string, bool> used_;
};

/// `--robot NAME` (a shipped robot) or `--robot FILE.urdf --base LINK --tip LINK`.
RobotModel loadRobot(const Args& args);

/// Collects key/value pairs and prints them as one JSON object or as aligned text.
class Report {
 public:
  void add(const std::string& key, double value);
  void add(const std::string& key, long value);
  void add(const std::string& key, const std::string& value);
  void print(bool json) const;

 private:
  std::vector<std::pair<std::string, std::string>> json_;  // key -> JSON literal
  std::vector<std::pair<std::string, std::string>> text_;
};

struct Timing {
  double mean_ms = 0, median_ms = 0, p90_ms = 0, max_ms = 0;
};
Timing summarize(std::vector<double> milliseconds);

inline double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

using Command = std::function<int(const Args&)>;
/// Registers a subcommand; use from a static initialiser in the subcommand's source file.
bool registerCommand(const std::string& name, const std::string& summary, Command command);

}  // namespace cmaplan::bench

#define CMAPLAN_BENCH_COMMAND(name, summary, fn) \
  static const bool cmaplan_bench_registered_##fn = ::cmaplan::bench::registerCommand(name, summary, fn)
