#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cmaplan/dmp/demonstration.hpp"
#include "cmaplan/errors.hpp"

namespace cmaplan {
namespace {

// CMAPLAN_TEST_DATA_DIR is <repo>/tests/data; the shipped demonstrations live in the package.
std::string shippedDemonstration(const std::string& name) {
  const std::filesystem::path repo = std::filesystem::path(CMAPLAN_TEST_DATA_DIR).parent_path().parent_path();
  return (repo / "python" / "cmaplan" / "data" / name).string();
}

// A valid demonstration as CSV text: 12 samples rotating about z.
std::string validCsv(int rows = 12) {
  std::ostringstream out;
  out.precision(17);
  out << "t,x,y,z,qx,qy,qz,qw\n";
  for (int i = 0; i < rows; ++i) {
    const double a = 0.1 * i;
    out << 0.01 * i << "," << 0.1 * i << ",0.0," << 0.2 << ",0,0," << std::sin(a / 2) << "," << std::cos(a / 2) << "\n";
  }
  return out.str();
}

// Replaces line `line_no` (1-based) of `text` with `replacement`.
std::string withLine(const std::string& text, int line_no, const std::string& replacement) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  for (int k = 1; std::getline(in, line); ++k) out << (k == line_no ? replacement : line) << "\n";
  return out.str();
}

// Expects parseDemonstrationCsv to throw std::invalid_argument mentioning every one of `parts`.
void expectRejected(const std::string& text, const std::vector<std::string>& parts) {
  try {
    parseDemonstrationCsv(text, "demo.csv");
    FAIL() << "accepted:\n" << text;
  } catch (const std::invalid_argument& e) {
    for (const auto& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(Demonstration, ParsesValidCsv) {
  const Demonstration d = parseDemonstrationCsv(validCsv(), "demo.csv");
  ASSERT_EQ(d.size(), 12);
  EXPECT_DOUBLE_EQ(d.t[11], 0.11);
  EXPECT_NEAR(d.duration(), 0.11, 1e-15);
  EXPECT_NEAR(d.poses[5].translation().x(), 0.5, 1e-15);
  const Eigen::AngleAxisd aa(d.poses[5].rotation());
  EXPECT_NEAR(aa.angle(), 0.5, 1e-12);
  EXPECT_NEAR(aa.axis().z(), 1.0, 1e-12);
  EXPECT_EQ(d.positions().rows(), 12);
  EXPECT_EQ(d.quaternions().cols(), 4);
}

TEST(Demonstration, ToleratesWhitespaceBlankLinesAndCrLf) {
  std::string text = validCsv();
  text = " t , x,y ,z,qx,  qy,qz,qw \r\n" + text.substr(text.find('\n') + 1) + "\n\n";
  EXPECT_EQ(parseDemonstrationCsv(text).size(), 12);
}

TEST(Demonstration, RenormalisesNearlyUnitQuaternions) {
  const std::string text = withLine(validCsv(), 4, "0.02,0.2,0,0.2,0,0,0,1.0005");
  const Demonstration d = parseDemonstrationCsv(text);
  EXPECT_TRUE(d.poses[2].rotation().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(Demonstration, RejectsEachBadInputNamingTheLine) {
  const std::string ok = validCsv();
  expectRejected(withLine(ok, 1, "t,x,y,z,qw,qx,qy,qz"), {"line 1", "expected the header", "t,x,y,z,qx,qy,qz,qw"});
  expectRejected(withLine(ok, 5, "0.04,nan,0,0.2,0,0,0,1"), {"line 5", "finite", "'x'"});
  expectRejected(withLine(ok, 6, "0.01,0.5,0,0.2,0,0,0,1"), {"line 6", "strictly increasing", "0.01"});
  expectRejected(withLine(ok, 7, "0.04,0.5,0,0.2,0,0,0,1"), {"line 7", "strictly increasing"});  // equal time
  expectRejected(withLine(ok, 8, "0.065,0.5,0,0.2,0,0,0,0.9"), {"line 8", "unit quaternion", "0.9"});
  expectRejected(withLine(ok, 9, "0.075,0.5,0,0.2,0,0,1"), {"line 9", "8 comma-separated values", "got 7"});
  expectRejected(withLine(ok, 10, "0.085,0.5,zero,0.2,0,0,0,1"), {"line 10", "'y'", "zero"});
  expectRejected(withLine(ok, 11, "0.095,0.5,0,0.2,0,0,0,"), {"line 11", "empty field", "'qw'"});
  expectRejected(validCsv(9), {"at least 10 samples", "got 9"});
  expectRejected("", {"expected the header", "empty file"});
}

TEST(Demonstration, MissingFileIsFileNotFound) {
  EXPECT_THROW(loadDemonstrationCsv("/nonexistent/pour.csv"), FileNotFound);
}

TEST(Demonstration, QuaternionsKeepOneHemisphere) {
  // Alternate the sign of the stored quaternions: same rotations, discontinuous representation.
  std::istringstream in(validCsv());
  std::ostringstream out;
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  for (int i = 0; std::getline(in, line); ++i) {
    if (i % 2 == 1) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string s; std::getline(ss, s, ',');) f.push_back(s);
      for (int k = 4; k < 8; ++k) f[k] = (f[k][0] == '-') ? f[k].substr(1) : "-" + f[k];
      line = f[0];
      for (int k = 1; k < 8; ++k) line += "," + f[k];
    }
    out << line << "\n";
  }
  const Eigen::MatrixXd q = parseDemonstrationCsv(out.str()).quaternions();
  EXPECT_GE(q(0, 3), 0.0);
  for (Eigen::Index i = 1; i < q.rows(); ++i) EXPECT_GT(q.row(i).dot(q.row(i - 1)), 0.9);
}

TEST(Demonstration, SaveAndLoadRoundTrip) {
  const Demonstration d = parseDemonstrationCsv(validCsv(30));
  const std::string path = (std::filesystem::temp_directory_path() / "cmaplan_demo_roundtrip.csv").string();
  saveDemonstrationCsv(d, path);
  const Demonstration back = loadDemonstrationCsv(path);
  std::remove(path.c_str());
  ASSERT_EQ(back.size(), d.size());
  EXPECT_EQ(back.t, d.t);
  for (int i = 0; i < d.size(); ++i) EXPECT_TRUE(back.poses[i].isApprox(d.poses[i], 1e-15));
}

TEST(Demonstration, FromArraysChecksTheSameThings) {
  const Demonstration d = parseDemonstrationCsv(validCsv(12));
  Eigen::VectorXd t = d.t;
  Eigen::MatrixXd p = d.positions(), q = d.quaternions();
  EXPECT_EQ(makeDemonstration(t, p, q, "demo.npz").size(), 12);
  Eigen::MatrixXd bad_q = q;
  bad_q.row(3) *= 1.1;
  try {
    makeDemonstration(t, p, bad_q, "demo.npz");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("demo.npz, sample 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(makeDemonstration(t, p.leftCols(2), q, "demo.npz"), std::invalid_argument);
  t[4] = t[3];
  EXPECT_THROW(makeDemonstration(t, p, q, "demo.npz"), std::invalid_argument);
  EXPECT_THROW(makeDemonstration(d.t, std::vector<Pose>(d.poses.begin(), d.poses.end() - 1)), std::invalid_argument);
}

class ShippedDemonstration : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedDemonstration, LoadsAndIsPlausible) {
  const Demonstration d = loadDemonstrationCsv(shippedDemonstration(GetParam()));
  EXPECT_GE(d.size(), 200);
  EXPECT_GT(d.duration(), 2.0);
  EXPECT_LT(d.duration(), 10.0);
  const double rate = (d.size() - 1) / d.duration();
  EXPECT_GE(rate, 100.0);
  EXPECT_LE(rate, 200.0);
  // Continuous motion: no jump between samples above 2 cm or 0.1 rad.
  for (int i = 1; i < d.size(); ++i) {
    EXPECT_LT((d.poses[i].translation() - d.poses[i - 1].translation()).norm(), 0.02) << i;
    EXPECT_LT(Eigen::AngleAxisd(d.poses[i - 1].rotation().transpose() * d.poses[i].rotation()).angle(), 0.1) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Files, ShippedDemonstration, ::testing::Values("pour_demo.csv", "scoop_demo.csv"));

TEST(ShippedDemonstration, PourTiltsOverTheBowlAndScoopEndsLevel) {
  const Demonstration pour = loadDemonstrationCsv(shippedDemonstration("pour_demo.csv"));
  // The cup starts upright 40 cm from the bowl (at the origin) and ends tilted past 90 degrees.
  EXPECT_NEAR(pour.poses.front().translation().head<2>().norm(), 0.40, 0.01);
  const Eigen::Vector3d axis_start = pour.poses.front().rotation().col(2),
                        axis_end = pour.poses.back().rotation().col(2);
  EXPECT_GT(axis_start.z(), 0.99);
  EXPECT_LT(axis_end.z(), -0.3);
  EXPECT_LT(pour.poses.back().translation().head<2>().norm(), 0.10);
  const Demonstration scoop = loadDemonstrationCsv(shippedDemonstration("scoop_demo.csv"));
  EXPECT_GT(scoop.poses.front().rotation().col(2).z(), 0.99);
  EXPECT_GT(scoop.poses.back().rotation().col(2).z(), 0.99);
  double lowest = 1e9;
  for (const Pose& p : scoop.poses) lowest = std::min(lowest, p.translation().z());
  EXPECT_LT(lowest, 0.04);
}

}  // namespace
}  // namespace cmaplan
