// cmaplan-bench: measures cmaplan's kernels on this machine. `cmaplan-bench --help` lists commands.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "bench.hpp"
#include "cmaplan/errors.hpp"
#include "cmaplan/instruction_set.hpp"

namespace cmaplan::bench {
namespace {

struct Entry {
  std::string summary;
  Command command;
};

std::map<std::string, Entry>& registry() {
  static std::map<std::string, Entry> commands;
  return commands;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void usage() {
  std::cout << "usage: cmaplan-bench COMMAND [--robot panda|kuka_iiwa|FILE.urdf] [--base LINK --tip LINK]\n"
               "                     [--samples N] [--seed S] [--simd scalar|avx2|avx512] [--json]\n\ncommands:\n";
  for (const auto& [name, entry] : registry()) std::printf("  %-10s %s\n", name.c_str(), entry.summary.c_str());
}

}  // namespace

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string key = argv[i];
    if (key.rfind("--", 0) != 0) throw std::invalid_argument("expected an option starting with --, got '" + key + "'");
    key = key.substr(2);
    if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
      values_[key] = argv[++i];
    } else {
      values_[key] = "1";
    }
  }
}

std::string Args::get(const std::string& key, const std::string& fallback) const {
  used_[key] = true;
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

long Args::getInt(const std::string& key, long fallback) const {
  const std::string v = get(key, std::to_string(fallback));
  try {
    size_t pos = 0;
    const long out = std::stol(v, &pos);
    if (pos == v.size()) return out;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--" + key + ": expected an integer, got '" + v + "'");
}

double Args::getDouble(const std::string& key, double fallback) const {
  const std::string v = get(key, number(fallback));
  try {
    size_t pos = 0;
    const double out = std::stod(v, &pos);
    if (pos == v.size()) return out;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--" + key + ": expected a number, got '" + v + "'");
}

bool Args::flag(const std::string& key) const { return get(key, "0") != "0"; }

void Args::rejectUnused() const {
  for (const auto& [key, value] : values_) {
    if (!used_.count(key)) throw std::invalid_argument("unknown option --" + key + " for this command");
  }
}

RobotModel loadRobot(const Args& args) {
  const std::string robot = args.get("robot", "panda");
  const std::string base = args.get("base", "");
  const std::string tip = args.get("tip", "");
  if (robot.size() > 5 && robot.substr(robot.size() - 5) == ".urdf") {
    if (base.empty() || tip.empty()) throw std::invalid_argument("--robot FILE.urdf needs --base LINK and --tip LINK");
    RobotModelOptions options;
    options.base_link = base;
    options.tip_link = tip;
    return RobotModel::fromUrdfFile(robot, options);
  }
  if (!base.empty() || !tip.empty()) throw std::invalid_argument("--base/--tip only apply to --robot FILE.urdf");
  return RobotModel::builtin(robot);
}

void Report::add(const std::string& key, double value) {
  json_.emplace_back(key, number(value));
  text_.emplace_back(key, number(value));
}

void Report::add(const std::string& key, long value) {
  json_.emplace_back(key, std::to_string(value));
  text_.emplace_back(key, std::to_string(value));
}

void Report::add(const std::string& key, const std::string& value) {
  json_.emplace_back(key, jsonString(value));
  text_.emplace_back(key, value);
}

void Report::print(bool json) const {
  if (json) {
    std::string out = "{";
    for (size_t i = 0; i < json_.size(); ++i) out += (i ? ", " : "") + jsonString(json_[i].first) + ": " + json_[i].second;
    std::cout << out << "}" << std::endl;
    return;
  }
  size_t width = 0;
  for (const auto& kv : text_) width = std::max(width, kv.first.size());
  for (const auto& [key, value] : text_) std::printf("%-*s  %s\n", static_cast<int>(width), key.c_str(), value.c_str());
}

Timing summarize(std::vector<double> ms) {
  Timing t;
  if (ms.empty()) return t;
  std::sort(ms.begin(), ms.end());
  t.mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  t.median_ms = ms[ms.size() / 2];
  t.p90_ms = ms[std::min(ms.size() - 1, static_cast<size_t>(0.9 * static_cast<double>(ms.size())))];
  t.max_ms = ms.back();
  return t;
}

bool registerCommand(const std::string& name, const std::string& summary, Command command) {
  registry()[name] = Entry{summary, std::move(command)};
  return true;
}

}  // namespace cmaplan::bench

int main(int argc, char** argv) {
  using namespace cmaplan::bench;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage();
    return argc < 2 ? 2 : 0;
  }
  const auto it = registry().find(argv[1]);
  if (it == registry().end()) {
    std::cerr << "cmaplan-bench: unknown command '" << argv[1] << "'\n";
    usage();
    return 2;
  }
  try {
    const Args args(argc, argv, 2);
    // Every command runs on the instruction set asked for (default: CMAPLAN_SIMD, else the best).
    const std::string simd = args.get("simd", "");
    if (!simd.empty() && cmaplan::setInstructionSet(cmaplan::parseInstructionSet(simd)) !=
                             cmaplan::parseInstructionSet(simd)) {
      throw std::invalid_argument("--simd " + simd + ": this CPU has at most " +
                                  cmaplan::toString(cmaplan::supportedInstructionSet()));
    }
    return it->second.command(args);
  } catch (const cmaplan::FileNotFound& e) {
    std::cerr << "cmaplan-bench " << argv[1] << ": " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cmaplan-bench " << argv[1] << ": " << e.what() << "\n";
  }
  return 1;
}
