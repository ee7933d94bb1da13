// The walking metrics on a series built by hand: two feet of four sole points each, a plan of two
// footsteps, and a CoM that follows its reference but for a known error.
#include <gtest/gtest.h>

#include <cmath>

#include "core/experiment/metrics.h"

namespace counterpoise {
namespace {

// Four sole points of a 0.2 × 0.1 m sole centred on `centre`, carrying `force` between them.
void AddSole(int foot, const Eigen::Vector2d& centre, double force, GroundTruth* truth) {
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0.1, 0.05), Eigen::Vector2d(0.1, -0.05),
                                       Eigen::Vector2d(-0.1, 0.05), Eigen::Vector2d(-0.1, -0.05)}) {
    truth->soles.push_back({foot, centre + corner, force / 4});
  }
}

struct Walk {
  MetricSeries series;
  WalkingPlanInfo plan;
};

// Feet start at y = ±0.1 (the plant) where the plan has them at y = ±0.1 shifted by `plan_shift`;
// the right foot (1) steps to x = 0.15 at t = 2 s, landing `right_miss` off, then the left one to
// x = 0.15 at t = 3 s, loaded from 3.5 s on unless `left_never_loads`.
Walk MakeWalk(const Eigen::Vector2d& plan_shift, const Eigen::Vector2d& right_miss, bool left_never_loads,
              double airborne_from = -1, double airborne_to = -1) {
  Walk w;
  w.plan.initial_sole_centre = {Eigen::Vector2d(0, 0.1) + plan_shift, Eigen::Vector2d(0, -0.1) + plan_shift};
  w.plan.footsteps = {{1, Eigen::Vector2d(0.15, -0.1) + plan_shift, 2.5}, {0, Eigen::Vector2d(0.15, 0.1) + plan_shift, 3.5}};
  for (int r = 0; r <= 400; ++r) {
    const double t = 0.01 * r;
    GroundTruth truth;
    truth.com = Eigen::Vector3d(0.05 * t, 0, 0.7);
    const Eigen::Vector2d right = t < 2.0 ? Eigen::Vector2d(0, -0.1) : Eigen::Vector2d(0.15, -0.1) + right_miss;
    const Eigen::Vector2d left = t < 3.0 ? Eigen::Vector2d(0, 0.1) : Eigen::Vector2d(0.15, 0.1);
    const bool right_swing = t >= 1.5 && t < 2.0, left_swing = t >= 2.5 && (t < 3.0 || left_never_loads);
    const bool airborne = t >= airborne_from && t < airborne_to;
    AddSole(0, left, left_swing || airborne ? 0.0 : 300.0, &truth);
    AddSole(1, right, right_swing || airborne ? 0.0 : 300.0, &truth);
    Zmp zmp;
    zmp.position = truth.com.head<2>();
    zmp.valid = true;
    // The reference leads the true CoM by 4 mm from t = 1.2 s on, 7 mm at one instant.
    const Eigen::Vector2d reference = truth.com.head<2>() + Eigen::Vector2d(0, r == 250 ? 0.007 : 0.004);
    w.series.Append(t, zmp, truth, t >= 1.2 ? &reference : nullptr);
  }
  return w;
}

PlantStatus Completed() { return PlantStatus{Outcome::kCompleted, 4.0, ""}; }

TEST(WalkingMetrics, CountFootstepsAndMeasureTheirPlacementFromWhereEachFootStarted) {
  const Eigen::Vector2d shift(0.02, -0.01);  // the plan's standing differs from the plant's
  const Walk w = MakeWalk(shift, Eigen::Vector2d(0.003, 0.004), false);
  const nlohmann::json m = ComputeMetrics(w.series, Completed(), PlantInfo{}, 4.0, &w.plan);
  EXPECT_EQ(m.at("steps_completed").get<int>(), 2);
  EXPECT_NEAR(m.at("footstep_error_max_m").get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(m.at("com_tracking_error_max_m").get<double>(), 0.007, 1e-12);
}

TEST(WalkingMetrics, AStepWhoseFootCarriesNoWeightIsNotCompletedNorAreTheOnesAfter) {
  const Walk w = MakeWalk(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), true);
  const nlohmann::json m = ComputeMetrics(w.series, Completed(), PlantInfo{}, 4.0, &w.plan);
  EXPECT_EQ(m.at("steps_completed").get<int>(), 1);
  EXPECT_NEAR(m.at("footstep_error_max_m").get<double>(), 0.0, 1e-12);
}

TEST(WalkingMetrics, AreAbsentWithoutAPlanAndCountNothingAfterTheRunEnds) {
  const Walk w = MakeWalk(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), false);
  const nlohmann::json standing = ComputeMetrics(w.series, Completed(), PlantInfo{}, 4.0);
  EXPECT_FALSE(standing.contains("steps_completed"));
  EXPECT_FALSE(standing.contains("footstep_error_max_m"));
  WalkingPlanInfo late = w.plan;
  late.footsteps[1].loaded = 4.5;  // past the last logged row
  const nlohmann::json m = ComputeMetrics(w.series, Completed(), PlantInfo{}, 4.0, &late);
  EXPECT_EQ(m.at("steps_completed").get<int>(), 1);
}

// Half a tenth of a second with no foot on the floor: the margin of the other rows is still
// reported, and the time without support is counted.
TEST(WalkingMetrics, TimeWithoutSupportIsCountedApartFromTheMargin) {
  const Walk ground = MakeWalk(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), false);
  const Walk flight = MakeWalk(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), false, 1.0, 1.045);
  const nlohmann::json a = ComputeMetrics(ground.series, Completed(), PlantInfo{}, 4.0, &ground.plan);
  const nlohmann::json b = ComputeMetrics(flight.series, Completed(), PlantInfo{}, 4.0, &flight.plan);
  EXPECT_NEAR(a.at("zmp_unsupported_s").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(b.at("zmp_unsupported_s").get<double>(), 0.05, 1e-9) << "rows at t = 1.00 … 1.04 s";
  // The walk's smallest margin (−5 cm, the CoM between the feet over one sole) is elsewhere, so
  // leaving the rows in flight out changes nothing of it.
  ASSERT_TRUE(b.contains("zmp_margin_min_m"));
  EXPECT_DOUBLE_EQ(b.at("zmp_margin_min_m").get<double>(), a.at("zmp_margin_min_m").get<double>());
  EXPECT_NEAR(a.at("zmp_margin_min_m").get<double>(), -0.05, 1e-9);
}

}  // namespace
}  // namespace counterpoise
