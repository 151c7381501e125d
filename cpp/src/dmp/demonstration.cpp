// Demonstration loading, checking and saving.

#include "cmaplan/dmp/demonstration.hpp"

#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>

#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

constexpr std::array<const char*, 8> kColumns = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
constexpr const char* kHeader = "t,x,y,z,qx,qy,qz,qw";

std::string formatNumber(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();  // a trailing empty field counts
  return fields;
}

/// Samples as read, before the checks shared by every input path.
struct RawSamples {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Vector4d> q;  // x, y, z, w
};

/// The checks every demonstration passes, whatever its source; `where(i)` names sample i.
Demonstration validate(const RawSamples& raw, const std::string& source,
                       const std::function<std::string(size_t)>& where) {
  const size_t n = raw.t.size();
  Demonstration demo;
  demo.t.resize(static_cast<Eigen::Index>(n));
  demo.poses.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(raw.t[i]) || !raw.p[i].allFinite() || !raw.q[i].allFinite()) {
      throw std::invalid_argument(where(i) + ": expected finite numbers, got NaN or infinity");
    }
    if (i > 0 && !(raw.t[i] > raw.t[i - 1])) {
      throw std::invalid_argument(where(i) + ": expected a time greater than the previous sample's " +
                                  formatNumber(raw.t[i - 1]) + " s (strictly increasing), got " +
                                  formatNumber(raw.t[i]) + " s");
    }
    const double norm = raw.q[i].norm();
    if (!(std::abs(norm - 1.0) < kQuaternionNormTolerance)) {
      throw std::invalid_argument(where(i) + ": expected a unit quaternion (qx, qy, qz, qw) with | |q| - 1 | < " +
                                  formatNumber(kQuaternionNormTolerance) + ", got |q| = " + formatNumber(norm));
    }
    const Eigen::Quaterniond q(raw.q[i][3], raw.q[i][0], raw.q[i][1], raw.q[i][2]);
    Pose pose = Pose::Identity();
    pose.linear() = q.normalized().toRotationMatrix();
    pose.translation() = raw.p[i];
    demo.t[static_cast<Eigen::Index>(i)] = raw.t[i];
    demo.poses.push_back(pose);
  }
  if (n < static_cast<size_t>(kMinDemonstrationSamples)) {
    throw std::invalid_argument(source + ": expected at least " + std::to_string(kMinDemonstrationSamples) +
                                " samples, got " + std::to_string(n));
  }
  return demo;
}

double parseField(const std::string& field, const char* column, const std::string& where) {
  if (field.empty()) {
    throw std::invalid_argument(where + ": expected a number in column '" + column + "', got an empty field");
  }
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size()) {
    throw std::invalid_argument(where + ": expected a number in column '" + column + "', got '" + field + "'");
  }
  if (!std::isfinite(v)) {
    throw std::invalid_argument(where + ": expected a finite number in column '" + column + "', got '" + field + "'");
  }
  return v;
}

}  // namespace

Eigen::MatrixXd Demonstration::positions() const {
  Eigen::MatrixXd out(size(), 3);
  for (int i = 0; i < size(); ++i) out.row(i) = poses[i].translation().transpose();
  return out;
}

Eigen::MatrixXd Demonstration::quaternions() const { return continuousQuaternions(poses); }

Eigen::MatrixXd continuousQuaternions(const std::vector<Pose>& poses) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(poses.size()), 4);
  Eigen::Vector4d last = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < poses.size(); ++i) {
    Eigen::Vector4d q = Eigen::Quaterniond(poses[i].rotation()).coeffs();  // x, y, z, w
    // q and -q are the same rotation; keep the sequence on one side so that it is continuous.
    if ((i == 0 && q[3] < 0) || (i > 0 && q.dot(last) < 0)) q = -q;
    out.row(static_cast<Eigen::Index>(i)) = q.transpose();
    last = q;
  }
  return out;
}

Demonstration makeDemonstration(const Eigen::VectorXd& t, const Eigen::MatrixXd& positions,
                                const Eigen::MatrixXd& quaternions, const std::string& source) {
  const Eigen::Index n = t.size();
  require(positions.rows() == n && positions.cols() == 3,
          source + ": expected positions of shape (" + std::to_string(n) + ", 3), got (" +
              std::to_string(positions.rows()) + ", " + std::to_string(positions.cols()) + ")");
  require(quaternions.rows() == n && quaternions.cols() == 4,
          source + ": expected quaternions of shape (" + std::to_string(n) + ", 4) in x, y, z, w order, got (" +
              std::to_string(quaternions.rows()) + ", " + std::to_string(quaternions.cols()) + ")");
  RawSamples raw;
  for (Eigen::Index i = 0; i < n; ++i) {
    raw.t.push_back(t[i]);
    raw.p.emplace_back(positions.row(i).transpose());
    raw.q.emplace_back(quaternions.row(i).transpose());
  }
  return validate(raw, source, [&](size_t i) { return source + ", sample " + std::to_string(i); });
}

Demonstration makeDemonstration(const Eigen::VectorXd& t, const std::vector<Pose>& poses, const std::string& source) {
  require(static_cast<size_t>(t.size()) == poses.size(), source + ": expected as many times as poses, got " +
                                                             std::to_string(t.size()) + " times and " +
                                                             std::to_string(poses.size()) + " poses");
  RawSamples raw;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d r = poses[i].linear();
    const double error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!r.allFinite() || error > 1e-6 || r.determinant() < 0) {
      throw std::invalid_argument(source + ", sample " + std::to_string(i) +
                                  ": expected a rotation (R R^T = I, det R = +1), got an orthonormality error of " +
                                  formatNumber(error));
    }
    raw.t.push_back(t[static_cast<Eigen::Index>(i)]);
    raw.p.push_back(poses[i].translation());
    raw.q.push_back(Eigen::Quaterniond(r).coeffs());
  }
  return validate(raw, source, [&](size_t i) { return source + ", sample " + std::to_string(i); });
}

Demonstration parseDemonstrationCsv(const std::string& text, const std::string& source_name) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_header = false;
  RawSamples raw;
  std::vector<int> line_of_sample;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const std::string where = source_name + ", line " + std::to_string(line_no);
    const std::vector<std::string> fields = splitFields(line);
    if (!have_header) {
      bool ok = fields.size() == kColumns.size();
      for (size_t k = 0; ok && k < kColumns.size(); ++k) ok = fields[k] == kColumns[k];
      require(ok, where + ": expected the header '" + kHeader + "', got '" + trim(line) + "'");
      have_header = true;
      continue;
    }
    require(fields.size() == kColumns.size(),
            where + ": expected 8 comma-separated values (" + kHeader + "), got " + std::to_string(fields.size()));
    std::array<double, 8> v{};
    for (size_t k = 0; k < kColumns.size(); ++k) v[k] = parseField(fields[k], kColumns[k], where);
    raw.t.push_back(v[0]);
    raw.p.emplace_back(v[1], v[2], v[3]);
    raw.q.emplace_back(v[4], v[5], v[6], v[7]);
    line_of_sample.push_back(line_no);
  }
  require(have_header, source_name + ": expected the header '" + kHeader + "', got an empty file");
  return validate(raw, source_name,
                  [&](size_t i) { return source_name + ", line " + std::to_string(line_of_sample[i]); });
}

Demonstration loadDemonstrationCsv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw FileNotFound("demonstration file not found or not readable: " + path);
  std::ostringstream text;
  text << file.rdbuf();
  return parseDemonstrationCsv(text.str(), path);
}

std::string formatDemonstrationCsv(const Demonstration& demo) {
  require(static_cast<size_t>(demo.t.size()) == demo.poses.size(),
          "formatDemonstrationCsv: expected as many times as poses, got " + std::to_string(demo.t.size()) + " and " +
              std::to_string(demo.poses.size()));
  const Eigen::MatrixXd q = demo.quaternions();
  std::string out = std::string(kHeader) + "\n";
  for (int i = 0; i < demo.size(); ++i) {
    const Eigen::Vector3d p = demo.poses[i].translation();
    out += formatNumber(demo.t[i]);
    for (int k = 0; k < 3; ++k) out += "," + formatNumber(p[k]);
    for (int k = 0; k < 4; ++k) out += "," + formatNumber(q(i, k));
    out += "\n";
  }
  return out;
}

void saveDemonstrationCsv(const Demonstration& demo, const std::string& path) {
  const std::string text = formatDemonstrationCsv(demo);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error("saveDemonstrationCsv: cannot open '" + path + "' for writing");
  file << text;
  if (!file) throw std::runtime_error("saveDemonstrationCsv: writing '" + path + "' failed");
}

}  // namespace cmaplan
