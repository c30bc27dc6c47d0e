#include "modules/references/trajectory_csv.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "modules/core/bounded_file.hpp"
#include "modules/core/params.hpp"
#include "modules/references/circle_reference.hpp"
#include "tests/support/hostile_files.hpp"
#include "tests/references/test_support.hpp"

namespace agi {
namespace {

std::vector<TrajectoryRow> randomRows(int n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  auto v3 = [&] { return Vector3(u(rng), u(rng), u(rng)); };
  std::vector<TrajectoryRow> rows;
  for (int i = 0; i < n; ++i) {
    TrajectoryRow r;
    r.t = 0.1 * i + 1e-3 * std::abs(u(rng));
    r.p = v3();
    r.q = Quaternion(Eigen::AngleAxisd(u(rng), v3().normalized()));
    r.v = v3();
    r.w = v3();
    r.a = v3();
    r.alpha = v3();
    r.u = Vector4(u(rng), u(rng), u(rng), u(rng)) / 3.0;
    r.j = v3();
    r.s = v3() * 1e3;
    rows.push_back(r);
  }
  return rows;
}

void expectSameRows(const std::vector<TrajectoryRow>& a, const std::vector<TrajectoryRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t, b[i].t);
    EXPECT_EQ(a[i].p, b[i].p);
    EXPECT_EQ(a[i].q.coeffs(), b[i].q.coeffs());
    EXPECT_EQ(a[i].v, b[i].v);
    EXPECT_EQ(a[i].w, b[i].w);
    EXPECT_EQ(a[i].a, b[i].a);
    EXPECT_EQ(a[i].alpha, b[i].alpha);
    EXPECT_EQ(a[i].u, b[i].u);
    EXPECT_EQ(a[i].j, b[i].j);
    EXPECT_EQ(a[i].s, b[i].s);
  }
}

TEST(TrajectoryCsv, WriteThenReadIsExact) {
  const auto rows = randomRows(50);
  std::stringstream ss;
  writeTrajectoryCsv(ss, rows);
  const TrajectoryTable table = readTrajectoryCsv(ss, "mem.csv");
  EXPECT_TRUE(table.warnings.empty());
  expectSameRows(rows, table.rows);
  // And through a file.
  const auto path = (test::scratchDir("csv") / "round_trip.csv").string();
  writeTrajectoryCsv(path, rows);
  expectSameRows(rows, readTrajectoryCsv(path).rows);
}

TEST(TrajectoryCsv, HeaderIsTheThirtyColumnLayout) {
  std::stringstream ss;
  writeTrajectoryCsv(ss, {});
  EXPECT_EQ(ss.str(),
            "t,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,w_x,w_y,w_z,a_lin_x,a_lin_y,a_lin_z,a_rot_x,a_rot_y,a_rot_z,"
            "u_1,u_2,u_3,u_4,jerk_x,jerk_y,jerk_z,snap_x,snap_y,snap_z\n");
  EXPECT_EQ(trajectoryCsvColumns().size(), 30u);
}

TEST(TrajectoryCsv, ColumnsAreMatchedByNameAndUnknownOnesIgnoredWithAWarning) {
  std::stringstream ss("p_z,extra,t,p_y,p_x\n3,99,0,2,1\n3.5,99,1,2,1\n");
  const TrajectoryTable table = readTrajectoryCsv(ss, "mem.csv");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[1].p, Vector3(1.0, 2.0, 3.5));
  EXPECT_DOUBLE_EQ(table.rows[1].t, 1.0);
  bool warned = false;
  for (const auto& w : table.warnings) warned = warned || w.find("'extra'") != std::string::npos;
  EXPECT_TRUE(warned);
  // v derived from p.
  EXPECT_NEAR(table.rows[0].v.z(), 0.5, 1e-12);
}

TEST(TrajectoryCsv, MissingDerivativesAreDerivedFromPositions) {
  // Positions only, sampled from a circle at cruise: v, a, attitude follow by differences and flatness.
  CirclePlan plan;
  plan.laps = 3.0;
  const CircleReference circle(plan, test::kingfisher());
  std::stringstream ss;
  ss << "t,p_x,p_y,p_z\n";
  ss.precision(17);
  for (int i = 0; i <= 400; ++i) {
    const double t = 3.0 + 0.005 * i;
    const Vector3 p = circle.flatOutput(t).p;
    ss << t << "," << p.x() << "," << p.y() << "," << p.z() << "\n";
  }
  const TrajectoryTable table = readTrajectoryCsv(ss, "positions.csv");
  EXPECT_GE(table.warnings.size(), 5u);
  const TrajectoryRow& r = table.rows[200];
  const FlatOutput x = circle.flatOutput(r.t);
  EXPECT_LT((r.v - x.v).norm(), 1e-3);
  EXPECT_LT((r.a - x.a).norm(), 1e-2);
  const FlatAttitude att = flatAttitude(x.a, x.j, x.s, 0.0, 0.0, 0.0);
  EXPECT_LT(r.q.angularDistance(att.q), 1e-3);
  EXPECT_LT((r.w - att.w).norm(), 0.05);
}

void expectCsvError(const std::string& text, const std::vector<std::string>& words) {
  std::stringstream ss(text);
  try {
    readTrajectoryCsv(ss, "bad.csv");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.csv"), std::string::npos) << what;
    for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' not in: " << what;
  }
}

TEST(TrajectoryCsv, ErrorsNameTheFileLineColumnAndWhatWasExpected) {
  const std::string header = "t,p_x,p_y,p_z\n";
  expectCsvError(header + "0,1,2,3\n0.1,1,abc,3\n", {"bad.csv:3", "column 3 'p_y'", "'abc'", "expected a finite number"});
  expectCsvError(header + "0,1,2,3\n0.1,1,,3\n", {"bad.csv:3", "'p_y'", "expected a finite number"});
  expectCsvError(header + "0,1,2,3\n0.1,1,2\n", {"bad.csv:3", "expected 4 cells", "got 3"});
  expectCsvError(header + "0,1,2,3\n0.1,1,2,3,4\n", {"bad.csv:3", "expected 4 cells", "got 5"});
  expectCsvError(header + "0,1,2,3\n0.1,1,2,3\n0.1,1,2,3\n", {"bad.csv:4", "'t'", "greater than the previous"});
  expectCsvError(header + "0,1,2,3\n-1,1,2,3\n", {"bad.csv:3", "'t'", "greater than the previous"});
  expectCsvError("p_x,p_y,p_z\n1,2,3\n", {"bad.csv:1", "missing column 't'"});
  expectCsvError("t,v_x,v_y,v_z\n0,1,2,3\n", {"bad.csv:1", "'p_x'", "position"});
  expectCsvError("t,p_x,p_y,p_z,v_x,v_y\n0,1,2,3,4,5\n", {"bad.csv:1", "missing column 'v_z'", "all or none"});
  expectCsvError("t,p_x,p_y,p_z,p_x\n0,1,2,3,4\n", {"bad.csv:1", "'p_x'", "each column once"});
  expectCsvError("", {"empty file", "header"});
  expectCsvError(header, {"bad.csv:2", "at least one data row"});
  expectCsvError("t,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n0,1,2,3,0,0,0,0\n", {"bad.csv:2", "'q_w'", "non-zero quaternion"});
  expectCsvError(header + "0,1,2,nan\n", {"bad.csv:2", "'p_z'", "finite"});
  // Finite but beyond the flight area (such a reference flew and "completed" with an infinite RMSE).
  expectCsvError(header + "0,1,2,3\n0.1,1e300,2,3\n", {"bad.csv:3", "column 2 'p_x'", "'1e300'", "within +-1000 m"});
  try {
    readTrajectoryCsv("/nonexistent/traj.csv");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/traj.csv"), std::string::npos);
  }
}

TEST(TrajectoryCsv, ReadsTheTogtRaceTrajectory) {
  const std::string path = test::sourceDir() + "/../shared/data/external/togt-planner/togt_traj.csv";
  const TrajectoryTable table = readTrajectoryCsv(path);
  EXPECT_TRUE(table.warnings.empty());
  ASSERT_EQ(table.rows.size(), 823u);
  EXPECT_DOUBLE_EQ(table.rows.front().t, 0.0);
  EXPECT_NEAR(table.rows.back().t, 8.216, 1e-12);
  double top = 0.0;
  for (const auto& r : table.rows) top = std::max(top, r.v.norm());
  EXPECT_NEAR(top, 19.3, 0.1);
  EXPECT_TRUE(table.rows.front().p.isApprox(Vector3(-5.0, 4.5, 1.2)));
  for (const auto& r : table.rows) EXPECT_NEAR(r.q.norm(), 1.0, 1e-12);
}

TEST(BoundedTrajectoryCsv, DevZeroAFifoAndAHugeFileAreConfigErrorsNamingTheFile) {
  test::HostileFiles files;
  auto message = [](const std::string& path) {
    try {
      readTrajectoryCsv(path);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message("/dev/zero").find("/dev/zero: the trajectory file is a character device"), std::string::npos);
  const std::string fifo = files.fifo();
  EXPECT_NE(message(fifo).find(fifo + ": the trajectory file is a FIFO"), std::string::npos);
  const std::string huge = files.sparse(kConfigFileLimit + 1, "huge.csv");
  EXPECT_NE(message(huge).find(huge + ": the trajectory file has 67108865 bytes: expected at most"), std::string::npos)
      << message(huge);
}

TEST(BoundedTrajectoryCsv, AUtf8ByteOrderMarkBeforeTheHeaderIsSkipped) {
  test::HostileFiles files;
  const std::string p = files.text("bom.csv", "\xEF\xBB\xBFt,p_x,p_y,p_z\n0,1,2,3\n1,4,5,6\n");
  const TrajectoryTable table = readTrajectoryCsv(p);
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[1].t, 1.0);
  EXPECT_EQ(table.rows[1].p, Vector3(4, 5, 6));
  // Only at the very start: a mark inside the header is still an unknown column (a warning), not silently eaten.
  const std::string late = files.text("late.csv", "t,p_x,p_y,p_z,\xEF\xBB\xBFv_x\n0,1,2,3,0\n1,4,5,6,0\n");
  ASSERT_FALSE(readTrajectoryCsv(late).warnings.empty());
}

}  // namespace
}  // namespace agi
