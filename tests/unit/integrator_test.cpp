// The plant's integrators: the default against a tightly integrated reference on the paper's
// experiments, CVODE against Simbody's RK-Merson through a load, the treatment of control ticks,
// and solver failures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/experiment/runner.h"
#include "plants/humanoid/time_stepper.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::HasSubstr;

const std::string kPlant = "plant.simbody_humanoid.";

struct PaperRun {
  RunSummary summary;
  nlohmann::json metrics;
  testing::CsvTable trace;
};

PaperRun RunPaper(const std::string& file, std::vector<std::string> overrides, const std::string& tag) {
  const ExperimentConfig config = LoadExperiment(testing::SourcePath("experiments/paper/" + file), overrides);
  const auto dir = testing::FreshDir(tag);
  PaperRun run;
  run.summary = RunExperiment(config, {dir / "out", false, "", false});
  run.metrics = nlohmann::json::parse(testing::ReadText(dir / "out/metrics.json"));
  run.trace = testing::ReadCsv(dir / "out/trace.csv");
  return run;
}

// The paper's figures with the default settings against the same experiment integrated a thousand
// times more tightly (cvode_bdf at accuracy 1e-7): every millimetre metric (plateaus, deviations,
// peaks, returns) within 0.5 mm. Fig. 4 runs whole; it holds a posture, and even the tight run is
// cheap (about 5 s of CPU). With control, the tight run costs about 1.5 s of CPU per simulated
// second, so Figs. 5 and 6 run their first 14 s: all four loads and the plateau under the last one
// (the plateau metrics then read the window's last 1.5 s), which is where the two differ most.
void ExpectSameFigureAsTightReference(const std::string& file, std::vector<std::string> window) {
  std::vector<std::string> tight = window;
  tight.push_back(kPlant + "integrator=cvode_bdf");
  tight.push_back(kPlant + "accuracy=1e-7");
  const PaperRun fast = RunPaper(file, window, "default");
  const PaperRun reference = RunPaper(file, tight, "reference");
  ASSERT_EQ(fast.summary.outcome, Outcome::kCompleted) << fast.summary.message;
  ASSERT_EQ(reference.summary.outcome, Outcome::kCompleted) << reference.summary.message;
  int compared = 0;
  for (const auto& [key, value] : reference.metrics.items()) {
    if (key.size() < 2 || key.compare(key.size() - 2, 2, "_m") != 0) continue;
    ASSERT_TRUE(fast.metrics.contains(key)) << key;
    const double a = fast.metrics[key].get<double>(), b = value.get<double>();
    EXPECT_NEAR(a, b, 0.5e-3) << file << " " << key << ": default " << a << ", accuracy 1e-7 " << b
                              << ", difference " << a - b;
    ++compared;
  }
  EXPECT_GE(compared, 5) << "the plateau and steady-state metrics are missing";
}

TEST(Integrators, DefaultAgreesWithATightReferenceOnFig4) {
  ExpectSameFigureAsTightReference("fig4_no_control.yaml", {});
}
TEST(Integrators, DefaultAgreesWithATightReferenceOnFig5) {
  ExpectSameFigureAsTightReference("fig5_control_no_augmentation.yaml", {"duration=14"});
}
TEST(Integrators, DefaultAgreesWithATightReferenceOnFig6) {
  ExpectSameFigureAsTightReference("fig6_control_augmentation.yaml", {"duration=14"});
}

// Largest difference of columns between two traces logged at the same times, from `from` on.
double MaxDifference(const testing::CsvTable& a, const testing::CsvTable& b, const std::vector<std::string>& columns,
                     double from = 0.0) {
  EXPECT_EQ(a.rows.size(), b.rows.size());
  double worst = 0;
  for (std::size_t r = 0; r < std::min(a.rows.size(), b.rows.size()); ++r) {
    EXPECT_EQ(a.At(r, "t"), b.At(r, "t"));
    if (a.At(r, "t") < from) continue;
    for (const auto& c : columns) worst = std::max(worst, std::abs(a.At(r, c) - b.At(r, c)));
  }
  return worst;
}

// The default treatment of ticks — servo targets ramped over each control period (first-order
// hold), the integrator stopping at every tick without a restart — against the plainest one, a
// sample-and-hold with the integrator restarted at every tick, integrated a thousand times more
// tightly. Two loads happen in the window; the controller acts from 1 s on.
TEST(Integrators, TickTreatmentStaysWithinHalfAMillimetreOfATightReference) {
  const std::vector<std::string> window = {"duration=8"};
  std::vector<std::string> reference = window;
  reference.push_back(kPlant + "integrator=cvode_bdf");
  reference.push_back(kPlant + "accuracy=1e-7");
  reference.push_back(kPlant + "command_interpolation=zero_order_hold");
  const PaperRun tight = RunPaper("fig6_control_augmentation.yaml", reference, "reference");
  ASSERT_EQ(tight.summary.outcome, Outcome::kCompleted) << tight.summary.message;
  // The default, and cvode_bdf. The robot starts on its soles but not at rest on them: in the
  // first 20 ms its ZMP moves by 15 mm, a transient of the contact that cvode_bdf, starting
  // with microsecond steps, resolves to 0.07 mm, and the default, starting at the tick under a
  // local error check that filters the stiff modes, to 0.57 mm at t = 0.01 s (docs/integrators.md).
  // The default is held to the bound from 20 ms on, cvode_bdf throughout.
  for (const char* integrator : {"default", "cvode_bdf"}) {
    std::vector<std::string> overrides = window;
    const bool is_default = std::string(integrator) == "default";
    if (!is_default) overrides.push_back(kPlant + "integrator=" + integrator);
    const PaperRun fast = RunPaper("fig6_control_augmentation.yaml", overrides, integrator);
    ASSERT_EQ(fast.summary.outcome, Outcome::kCompleted) << fast.summary.message;
    const double from = is_default ? 0.02 : 0.0;
    const double com = MaxDifference(fast.trace, tight.trace, {"true_com_x", "true_com_y"}, from);
    const double zmp = MaxDifference(fast.trace, tight.trace, {"zmp_x", "zmp_y"}, from);
    std::printf("[tick treatment] %s against the reference from t = %.2f s: true CoM %.4f mm, ZMP %.3f mm\n",
                integrator, from, 1e3 * com, 1e3 * zmp);
    EXPECT_LE(com, 0.5e-3) << integrator << ": true CoM differs from the reference by up to " << com << " m";
    EXPECT_LE(zmp, 0.5e-3) << integrator << ": ZMP differs from the reference by up to " << zmp << " m";
    // The reference really is a different computation: far more work.
    EXPECT_GT(tight.trace.Last("integrator_rhs_evaluations"), 3 * fast.trace.Last("integrator_rhs_evaluations"));
  }
}

// An independent cross-check: Simbody's explicit RK-Merson against cvode_bdf, both at the default
// accuracy, through a load (1 kg onto the basket at 0.1 s, ramped over 50 ms), at every logged
// sample of the true CoM and the ZMP. RK-Merson's steps are bounded by the stability of the stiff
// contact and servos (about 6.6 s of CPU per simulated second), so the window is half a second;
// the figures above are checked against the tight cvode_bdf run instead.
TEST(Integrators, CvodeAndRkMersonAgreeThroughALoad) {
  const std::vector<std::string> window = {
      "duration=0.5", kPlant + "payloads=[{time: 0.1, name: box, mass: 1.0, action: load, duration: 0.05}]"};
  std::vector<std::string> cvode = window, merson = window;
  cvode.push_back(kPlant + "integrator=cvode_bdf");
  merson.push_back(kPlant + "integrator=rk_merson");
  const PaperRun a = RunPaper("fig6_control_augmentation.yaml", cvode, "cvode");
  const PaperRun b = RunPaper("fig6_control_augmentation.yaml", merson, "merson");
  ASSERT_EQ(a.summary.outcome, Outcome::kCompleted) << a.summary.message;
  ASSERT_EQ(b.summary.outcome, Outcome::kCompleted) << b.summary.message;
  const double com = MaxDifference(a.trace, b.trace, {"true_com_x", "true_com_y"});
  const double zmp = MaxDifference(a.trace, b.trace, {"zmp_x", "zmp_y"});
  EXPECT_LE(com, 0.5e-3) << "true CoM: cvode_bdf and rk_merson differ by up to " << com << " m";
  EXPECT_LE(zmp, 0.5e-3) << "ZMP: cvode_bdf and rk_merson differ by up to " << zmp << " m";
  EXPECT_NEAR(b.trace.Last("true_payload_mass"), 1.0, 1e-12);
}

class EveryIntegrator : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryIntegrator, StandsAndLoadsTheBasket) {
  const PaperRun run = RunPaper("fig6_control_augmentation.yaml",
                           {kPlant + "integrator=" + GetParam(), "duration=0.3",
                            kPlant + "payloads=[{time: 0.1, name: box, mass: 1.0, action: load, duration: 0.05}]"},
                           GetParam());
  ASSERT_EQ(run.summary.outcome, Outcome::kCompleted) << run.summary.message;
  EXPECT_GT(run.trace.Last("integrator_steps"), 0);
  EXPECT_NEAR(run.trace.Last("true_payload_mass"), 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Integrators, EveryIntegrator,
                         ::testing::Values("cvode_bdf", "linearly_implicit_bdf2", "rosenbrock_euler", "cpodes", "rk_merson", "rk3",
                                           "semi_explicit_euler2"));

// An impossible budget of steps ends the run as integrator_failed with the solver's message and
// the simulated time, for CVODE (its own "mxstep" message), for the linearly implicit ones (which
// take one step a tick where they can, so their step is bounded below the tick too) and for a
// Simbody integrator.
TEST(Integrators, ATinyStepLimitEndsTheRunAsIntegratorFailed) {
  for (const std::string integrator : {"cvode_bdf", "linearly_implicit_bdf2", "rosenbrock_euler", "rk_merson"}) {
    std::vector<std::string> overrides = {kPlant + "integrator=" + integrator, kPlant + "max_steps=1", "duration=0.5"};
    if (integrator != "cvode_bdf" && integrator != "rk_merson") overrides.push_back(kPlant + "max_step=0.0005");
    const PaperRun run = RunPaper("fig6_control_augmentation.yaml", overrides, integrator);
    EXPECT_EQ(run.summary.outcome, Outcome::kIntegratorFailed) << integrator;
    EXPECT_THAT(run.summary.message, HasSubstr(integrator + " failed at t = ")) << run.summary.message;
    EXPECT_THAT(run.summary.message, HasSubstr("plant.max_steps")) << run.summary.message;
    if (integrator == "cvode_bdf") {
      EXPECT_THAT(run.summary.message, HasSubstr("mxstep")) << run.summary.message;
    }
    EXPECT_EQ(run.metrics["outcome"], "integrator_failed");
    EXPECT_LT(run.metrics["outcome_time_s"].get<double>(), 0.5);
  }
}

// The linearly implicit integrators on a pendulum held by a spring and damper far too stiff for an
// explicit step of 1 ms (overdamped: modes at about −50 and −20,000 1/s, against explicit Euler's
// bound of −2/h): one step per tick, the motion settled to the static equilibrium, where the spring's
// torque balances gravity's, and the state they leave realized to Stage::Acceleration for the sensors.
class LinearlyImplicit : public ::testing::TestWithParam<std::string> {};

TEST_P(LinearlyImplicit, StepsAStiffPendulumOnceATick) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  const double g = 9.81, mass = 1.0, length = 1.0, stiffness = 1e6, damping = 2e4;
  SimTK::Force::Gravity(forces, matter, -SimTK::YAxis, g);
  SimTK::Body::Rigid body(SimTK::MassProperties(mass, SimTK::Vec3(0), SimTK::Inertia(0)));
  SimTK::MobilizedBody::Pin pendulum(matter.Ground(), SimTK::Transform(), body,
                                     SimTK::Transform(SimTK::Vec3(0, length, 0)));
  SimTK::Force::MobilityLinearSpring(forces, pendulum, SimTK::MobilizerUIndex(0), stiffness, 0.0);
  SimTK::Force::MobilityLinearDamper(forces, pendulum, SimTK::MobilizerUIndex(0), damping);
  system.realizeTopology();
  SimTK::State initial = system.getDefaultState();
  pendulum.setOneQ(initial, 0, 0.01);
  TimeStepperOptions options;
  options.integrator = GetParam();
  auto stepper = MakeTimeStepper(system, initial, options);
  // The first ticks resolve the fast mode's start (c/I = 20,000 1/s) in shorter steps, as the
  // error check asks; once it has decayed, one step a tick, where explicit Euler would need ten.
  const int ticks = 1000, settling = 100;
  for (int k = 1; k <= settling; ++k) stepper->StepTo(k * 1e-3);
  const long steps_settling = stepper->steps();
  for (int k = settling + 1; k <= ticks; ++k) stepper->StepTo(k * 1e-3);
  EXPECT_EQ(stepper->steps() - steps_settling, ticks - settling);
  EXPECT_GE(stepper->state().getSystemStage(), SimTK::Stage::Acceleration);
  // The pendulum hangs below the pin: gravity's torque m·g·l·sin(q) about the pin, against −k·q.
  double q = 0;
  for (int i = 0; i < 50; ++i) q -= (stiffness * q + mass * g * length * std::sin(q)) / (stiffness + mass * g * length * std::cos(q));
  const double reached = pendulum.getOneQ(stepper->state(), 0);
  EXPECT_NEAR(reached, q, 1e-9) << "equilibrium " << q << ", reached " << reached;
  EXPECT_NEAR(pendulum.getOneU(stepper->state(), 0), 0.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Integrators, LinearlyImplicit, ::testing::Values("linearly_implicit_bdf2", "rosenbrock_euler"));

TEST(Integrators, AnUnknownIntegratorIsRefusedWithTheChoices) {
  try {
    LoadExperiment(testing::SourcePath("experiments/paper/fig6_control_augmentation.yaml"),
                   {kPlant + "integrator=euler"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("integrator"));
    EXPECT_THAT(e.what(), HasSubstr("cvode_bdf"));
  }
}

}  // namespace
}  // namespace counterpoise
