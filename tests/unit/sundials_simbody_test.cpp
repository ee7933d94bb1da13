// SUNDIALS 6 (CVODE, linked statically with hidden symbols) and Simbody (whose libSimTKmath
// exports an old bundled SUNDIALS) in one process: both must work, and agree.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plants/cvode/cvode_solver.h"

namespace counterpoise {
namespace {

TEST(SundialsWithSimbody, CvodeSolvesAnOdeWithProjection) {
  // Rotation at unit rate: the exact solution stays on the unit circle.
  const double y0[2] = {1.0, 0.0};
  CvodeSolver::Options options;
  options.relative_tolerance = 1e-8;
  options.absolute_tolerance = 1e-10;
  options.max_steps = 100000;
  int projections = 0;
  CvodeSolver solver(
      2, 0.0, y0,
      [](double, const double* y, double* ydot) {
        ydot[0] = -y[1];
        ydot[1] = y[0];
        return true;
      },
      options,
      [&](double, double* y) {
        const double norm = std::hypot(y[0], y[1]);
        y[0] /= norm;
        y[1] /= norm;
        ++projections;
        return true;
      });
  double y[2];
  ASSERT_TRUE(solver.StepTo(10.0, y)) << solver.error();
  EXPECT_NEAR(solver.time(), 10.0, 1e-12);
  EXPECT_NEAR(y[0], std::cos(10.0), 1e-6);
  EXPECT_NEAR(y[1], std::sin(10.0), 1e-6);
  EXPECT_NEAR(std::hypot(y[0], y[1]), 1.0, 1e-10);
  EXPECT_GT(projections, 0);
  EXPECT_EQ(CvodeSolver::SundialsVersion(), "6.4.1");
}

TEST(SundialsWithSimbody, CvodeReportsFailuresWithItsOwnMessage) {
  const double y0[1] = {1.0};
  CvodeSolver::Options options;
  options.max_steps = 5;  // far too few for this stiff problem over [0, 100]
  CvodeSolver solver(1, 0.0, y0, [](double t, const double* y, double* ydot) {
    ydot[0] = -1000.0 * (y[0] - std::cos(t));
    return true;
  }, options);
  double y[1];
  EXPECT_FALSE(solver.StepTo(100.0, y));
  EXPECT_NE(solver.error().find("CVODE"), std::string::npos) << solver.error();
  EXPECT_NE(solver.error().find("mxstep"), std::string::npos) << solver.error();
}

// A Simbody pendulum integrated three ways in this process: Simbody's RK-Merson, Simbody's own
// CPodes (its bundled SUNDIALS), and CVODE 6 driving the same Simbody system through State::Y.
TEST(SundialsWithSimbody, SimbodyAndCvodeIntegrateTheSamePendulum) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::Gravity(forces, matter, -SimTK::YAxis, 9.81);
  SimTK::Body::Rigid body(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(0.01)));
  SimTK::MobilizedBody::Pin pendulum(matter.Ground(), SimTK::Transform(), body,
                                     SimTK::Transform(SimTK::Vec3(0, 1.0, 0)));
  system.realizeTopology();
  SimTK::State initial = system.getDefaultState();
  pendulum.setOneQ(initial, 0, 0.5);
  const double t_end = 1.0;  // about half a period: the pendulum is near the other side

  auto run_simbody = [&](SimTK::Integrator& integ) {
    integ.setAccuracy(1e-8);
    integ.initialize(initial);
    while (integ.getTime() < t_end) integ.stepTo(t_end);
    return pendulum.getOneQ(integ.getState(), 0);
  };
  SimTK::RungeKuttaMersonIntegrator merson(system);
  SimTK::CPodesIntegrator cpodes(system);
  const double q_merson = run_simbody(merson);
  const double q_cpodes = run_simbody(cpodes);

  SimTK::State state = initial;
  system.realize(state, SimTK::Stage::Acceleration);
  const int n = state.getNY();
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) y[i] = state.getY()[i];
  CvodeSolver::Options options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12;
  options.max_steps = 100000;
  CvodeSolver cvode(n, 0.0, y.data(), [&](double t, const double* yin, double* ydot) {
    state.setTime(t);
    for (int i = 0; i < n; ++i) state.updY()[i] = yin[i];
    system.realize(state, SimTK::Stage::Acceleration);
    for (int i = 0; i < n; ++i) ydot[i] = state.getYDot()[i];
    return true;
  }, options);
  ASSERT_TRUE(cvode.StepTo(t_end, y.data())) << cvode.error();
  const double q_cvode = y[0];

  // The undamped pendulum swings through q = -0.5 and back: all three agree closely.
  EXPECT_NEAR(q_cpodes, q_merson, 1e-6);
  EXPECT_NEAR(q_cvode, q_merson, 1e-6);
  EXPECT_GT(std::abs(q_merson - 0.5), 0.1);  // it really moved
}

}  // namespace
}  // namespace counterpoise
