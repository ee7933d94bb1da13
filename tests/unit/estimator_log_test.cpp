// Wrist logs: the reader's checks (each bad input names the row and the column), dropouts, free
// column order, and `counterpoise estimate` end to end on a synthetic log.
#include "core/experiment/estimator_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/framework/errors.h"
#include "core/model/payload_math.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

std::string ThrownBy(const std::string& path, bool need_motion) {
  try {
    ReadWristLog(path, need_motion);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// A 1.5 kg object 2 cm off the axis below a static, tilted sensor, with extra columns and the
// columns in another order than the runner writes them.
std::string SyntheticLog(int rows, double mass, bool motion) {
  RigidBodyInertia body;
  body.mass = mass;
  body.com = Eigen::Vector3d(0.02, -0.01, -0.15);
  const Eigen::Vector3d g = Eigen::Vector3d(0.5, -0.3, -9.79).normalized() * 9.81;
  const Wrench w = CalcStaticBodyWrench(body, g);
  std::string text = "gz,gy,gx,t,note,tz,ty,tx,fz,fy,fx";
  if (motion) text += ",ax,ay,az,wx,wy,wz,dwx,dwy,dwz";
  text += "\n";
  for (int k = 0; k < rows; ++k) {
    std::ostringstream row;
    row.precision(17);
    row << g.z() << ',' << g.y() << ',' << g.x() << ',' << 0.001 * k << ",7," << w.torque.z() << ',' << w.torque.y()
        << ',' << w.torque.x() << ',' << w.force.z() << ',' << w.force.y() << ',' << w.force.x();
    if (motion) row << ",0,0,0,0,0,0,0,0,0";
    text += row.str() + "\n";
  }
  return text;
}

TEST(EstimatorLog, ReadsColumnsInAnyOrderAndIgnoresExtras) {
  const auto dir = testing::FreshDir("log");
  testing::WriteText(dir / "in.csv", SyntheticLog(5, 1.5, false));
  const WristLog log = ReadWristLog((dir / "in.csv").string(), false);
  ASSERT_EQ(log.samples.size(), 5u);
  EXPECT_FALSE(log.has_motion_columns);
  EXPECT_FALSE(log.samples[0].has_motion);
  EXPECT_NEAR(CalcStaticMass(log.samples[3].wrench.force, log.samples[3].gravity), 1.5, 1e-12);
  EXPECT_DOUBLE_EQ(log.samples[4].t, 0.004);
  EXPECT_EQ(log.rows[0], 2);
}

TEST(EstimatorLog, RefusesBadInputNamingRowAndColumn) {
  const auto dir = testing::FreshDir("log");
  const std::string path = (dir / "in.csv").string();
  testing::WriteText(dir / "in.csv", "t,fx,fy,fz,tx,ty,tz,gx,gy\n0,1,2,3,4,5,6,7,8\n");
  EXPECT_THAT(ThrownBy(path, false), ContainsRegex("in.csv:1: missing column 'gz'"));

  testing::WriteText(dir / "in.csv", SyntheticLog(3, 1.0, false));
  EXPECT_THAT(ThrownBy(path, true), ContainsRegex("in.csv:1: missing column 'ax', which this estimator needs"));

  testing::WriteText(dir / "in.csv", "t,fx,fy,fz,tx,ty,tz,gx,gy,gz\n0,1,2,3,4,5,6,7,8,9\n0.1,1,2,abc,4,5,6,7,8,9\n");
  EXPECT_THAT(ThrownBy(path, false), ContainsRegex("in.csv:3: column 4 \\(fz\\): expected a number or nan, found 'abc'"));

  testing::WriteText(dir / "in.csv", "t,fx,fy,fz,tx,ty,tz,gx,gy,gz\n0.2,1,2,3,4,5,6,7,8,9\n0.1,1,2,3,4,5,6,7,8,9\n");
  EXPECT_THAT(ThrownBy(path, false),
              ContainsRegex("in.csv:3: column 1 \\(t\\): expected time to increase, found 0.1.* after 0.2.*row 2"));

  testing::WriteText(dir / "in.csv", "t,fx,fy,fz,tx,ty,tz,gx,gy,gz\n0.2,1,2,3,4,5,6,7,8\n");
  EXPECT_THAT(ThrownBy(path, false), ContainsRegex("in.csv:2: expected 10 cells as in the header, found 9"));
  EXPECT_THAT(ThrownBy((dir / "absent.csv").string(), false), HasSubstr("absent.csv: no such file"));
}

TEST(EstimatorLog, SkipsAndCountsDropouts) {
  const auto dir = testing::FreshDir("log");
  testing::WriteText(dir / "in.csv",
                     "t,fx,fy,fz,tx,ty,tz,gx,gy,gz,ax,ay,az,wx,wy,wz,dwx,dwy,dwz\n"
                     "0,0,0,-9.81,0,0,0,0,0,-9.81,0,0,0,0,0,0,0,0,0\n"
                     "0.001,nan,0,-9.81,0,0,0,0,0,-9.81,0,0,0,0,0,0,0,0,0\n"
                     "0.002,0,0,-9.81,0,0,0,0,0,-9.81,NaN,0,0,0,0,0,0,0,0\n"
                     "0.003,0,0,-9.81,0,0,0,0,0,-9.81,0,0,0,0,0,0,0,0,0\n");
  const WristLog static_log = ReadWristLog((dir / "in.csv").string(), false);
  EXPECT_EQ(static_log.dropouts, 1);  // a motion nan only drops the motion of its row
  ASSERT_EQ(static_log.samples.size(), 3u);
  EXPECT_FALSE(static_log.samples[1].has_motion);
  EXPECT_TRUE(static_log.samples[2].has_motion);
  const WristLog motion_log = ReadWristLog((dir / "in.csv").string(), true);
  EXPECT_EQ(motion_log.dropouts, 2);
  for (const auto& s : motion_log.samples) EXPECT_TRUE(std::isfinite(s.wrench.force.x()));
}

TEST(EstimateCommand, EstimatesARecordedLogAndWritesTheEstimates) {
  const auto dir = testing::FreshDir("estimate");
  testing::WriteText(dir / "in.csv", SyntheticLog(300, 1.5, true));
  for (const char* estimator : {"static_wrench", "ceres_inertial"}) {
    const auto result = testing::RunCommand(std::string(COUNTERPOISE_CLI) + " estimate --estimator " + estimator +
                                            " --set " + estimator + ".tool.source=none --log " + (dir / "in.csv").string() +
                                            " --out " + (dir / "out.csv").string() + " --force");
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const auto out = testing::ReadCsv(dir / "out.csv");
    EXPECT_EQ(out.header, (std::vector<std::string>{"t", "mass", "com_x", "com_y", "com_z", "valid"}));
    ASSERT_EQ(out.rows.size(), 300u);
    EXPECT_NEAR(out.Last("mass"), 1.5, 1e-6) << estimator;
    EXPECT_EQ(out.Last("valid"), 1.0) << estimator;
  }
}

TEST(EstimateCommand, BadInputExitsTwoNamingWhere) {
  const auto dir = testing::FreshDir("estimate");
  testing::WriteText(dir / "in.csv", SyntheticLog(10, 1.5, false));
  const std::string cli = std::string(COUNTERPOISE_CLI) + " estimate --log " + (dir / "in.csv").string() +
                          " --out " + (dir / "out.csv").string();
  auto r = testing::RunCommand(cli + " --estimator ceres_inertial");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing column 'ax'"));
  r = testing::RunCommand(cli + " --estimator static_wrench --set static_wrench.filter_window=0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("estimator.static_wrench.filter_window"));
  r = testing::RunCommand(cli + " --estimator oracle");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ground truth"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
}

}  // namespace
}  // namespace counterpoise
