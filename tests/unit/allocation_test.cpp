// The control tick allocates nothing on the heap once a run's state exists: the host's sensing
// (screen, floating-base estimate, wrist kinematics, ZMP, estimate gate), robot model update,
// static_wrench update, CoM–ZMP law and resolver (MECoM and the whole-body baseline).
//
// Its own executable: allocation_counter.h replaces malloc for the whole process.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "allocation_counter.h"
#include "core/framework/registry.h"
#include "core/model/kinematics.h"
#include "core/model/payload_math.h"
#include "core/model/model_description.h"
#include "core/experiment/runner.h"
#include "core/model/zmp.h"
#include "core/sensing/host_sensing.h"
#include "core/sensing/sensor_screen.h"
#include "tests/support/shaking_wrist.h"

namespace counterpoise {
namespace {

using testing::AllocationCounter;

std::string Sizes(const AllocationCounter& counter) {
  std::ostringstream text;
  const long shown = std::min<long>(counter.count(), AllocationCounter::kSizesKept);
  for (int i = 0; i < shown; ++i) text << (i ? ", " : "") << counter.size(i);
  if (counter.count() > shown) text << ", ...";
  return text.str();
}

#define SKIP_WITHOUT_COUNTER() \
  if (!AllocationCounter::kAvailable) GTEST_SKIP() << "a sanitizer owns the allocator: nothing to count"

// The counter sees the allocators the tick could use: operator new (the standard library) and
// Eigen's malloc-based storage, including the temporary of a product assigned without noalias().
TEST(Allocation, CounterSeesEveryAllocator) {
  SKIP_WITHOUT_COUNTER();
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(8, 8), b = Eigen::MatrixXd::Random(8, 8), c(8, 8);
  long news = 0, vectors = 0, eigen = 0, product = 0, noalias = 0;
  {
    AllocationCounter counter;
    auto p = std::make_unique<int>(1);
    news = counter.count();
    std::vector<double> v(5);
    vectors = counter.count() - news;
    Eigen::VectorXd x(7);
    eigen = counter.count() - news - vectors;
    const long before = counter.count();
    c = a * b;  // Eigen assumes aliasing: a temporary
    product = counter.count() - before;
    c.noalias() = a * b;
    noalias = counter.count() - before - product;
  }
  EXPECT_EQ(news, 1);
  EXPECT_EQ(vectors, 1);
  EXPECT_EQ(eigen, 1);
  EXPECT_EQ(product, 1);
  EXPECT_EQ(noalias, 0);
}

TEST(Allocation, RobotModelUpdateAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  const RobotModel model = LoadRobotModel("mahru");
  const KinematicModel km(model.robot);
  KinematicData data(km);
  const std::vector<PointMass> extra = {{model.robot.FindLink(model.description.payload_hands.front().link), 2.0,
                                         Eigen::Vector3d(0.0, 0.0, -0.1)}};
  Eigen::VectorXd q = InitialPosture(model);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, km.num_joints());
  const std::vector<AnkleSensorReading> ankles(2);
  AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    q[0] = 0.001 * k;
    UpdateKinematics(km, q, Pose(), &data);
    UpdateCenterOfMass(km, extra, &data);
    CalcPointJacobian(km, data, km.joint_link(km.num_joints() - 1), Eigen::Vector3d(0.1, 0, 0), &J);
    const Zmp zmp = CalcZmpFromAnkleSensors(ankles, Eigen::Vector3d(0, 0, -9.81));
    (void)zmp;
  }
  counter.Stop();
  EXPECT_EQ(counter.count(), 0) << "allocation sizes [bytes]: " << Sizes(counter);
}

// A real run of the default model: the plant advances and senses outside the count (its own
// business), the estimator and the controller are counted over every tick after the first, while
// the controller starts, the references are taken, a 1 kg object is loaded and the estimate
// becomes valid (the virtual link of eq. 8–9 appears mid-count). BalanceController::Update writes
// into a command the host sized once, so nothing at all may be allocated.
void CheckTick(const std::string& resolver, const std::vector<std::string>& more = {}) {
  std::vector<std::string> overrides = {
      "controller.com_zmp.resolver=" + resolver, "controller.com_zmp.start_time=0.02",
      "controller.com_zmp.reference_window=0.01",
      "plant.simbody_humanoid.payloads=[{time: 0.03, duration: 0.05, name: box, mass: 1.0, action: load, "
      "position: [0, 0, 0]}]"};
  overrides.insert(overrides.end(), more.begin(), more.end());
  const ExperimentConfig config = LoadExperiment(
      std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/paper/fig6_control_augmentation.yaml", overrides);
  Components c = BuildComponents(config);
  const RandomStreams random_streams(config.seed);
  auto sim = c.plant->AllocateState(RunContext{&random_streams});
  ASSERT_TRUE(sim->AdvanceTo(0.0).ok());
  // One estimator state, estimate and gate per wrist sensor, as the runner keeps them.
  const std::vector<std::string>& hands = c.plant->info().wrist_sensors;
  const std::size_t wrists = hands.size();
  SensorScreen screen(wrists);
  HostSensing host(c.plant->info(), c.plant->robot_model());
  std::vector<EstimateGateState> gates(wrists);
  SensorSnapshot sensors;
  // The runner's order (core/experiment/runner.cpp): raw readings taken over, screened, the host's sensing.
  auto sense = [&]() {
    TakeRawReadings(sim->Sense(), &sensors);
    AllocationCounter counter;
    screen.Repair(&sensors);
    host.Update(&sensors);
    screen.ScreenZmp(&sensors.zmp);
    counter.Stop();
    return counter.count();
  };
  sense();
  std::vector<std::unique_ptr<ComponentState>> estimator_states;
  for (std::size_t w = 0; w < wrists; ++w) {
    estimator_states.push_back(c.estimator->AllocateState(RunContext{&random_streams, &sensors, static_cast<int>(w)}));
  }
  std::vector<PayloadEstimate> estimates(wrists);
  auto controller_state = c.controller->AllocateState(RunContext{&random_streams, &sensors});
  const Eigen::Index n = sensors.joints.q.size();
  JointCommand command{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  long host_allocations = 0, estimator_allocations = 0, controller_allocations = 0, ticks = 0;
  std::vector<long> valid(wrists, 0);
  std::string unexpected;
  for (int k = 0; k <= 200; ++k) {
    if (k > 0) {
      ASSERT_TRUE(sim->AdvanceTo(k * 1e-3).ok()) << "tick " << k;
      const long n = sense();
      host_allocations += n;
      if (n > 0) unexpected += "\n  tick " + std::to_string(k) + ", host sensing: " + std::to_string(n);
    }
    const bool count = k >= 1;  // after the first tick
    {
      AllocationCounter counter;
      for (std::size_t w = 0; w < wrists; ++w) {
        estimates[w] = c.estimator->Update(EstimatorInput{sensors.wrists[w], nullptr}, *estimator_states[w]);
        estimates[w] = GateEstimate(config.estimate_gate, hands[w], k * 1e-3, estimates[w], &gates[w]);
      }
      counter.Stop();
      if (count) {
        estimator_allocations += counter.count();
        if (counter.count() > 0) unexpected += "\n  tick " + std::to_string(k) + ", estimator: " + Sizes(counter);
      }
    }
    {
      AllocationCounter counter;
      c.controller->Update(ControllerInput{sensors, estimates, nullptr}, *controller_state, &command);
      counter.Stop();
      if (count) {
        controller_allocations += counter.count();
        if (counter.count() > 0) unexpected += "\n  tick " + std::to_string(k) + ", com_zmp: " + Sizes(counter);
      }
    }
    if (count) ++ticks;
    for (std::size_t w = 0; w < wrists; ++w) valid[w] += estimates[w].valid && estimates[w].mass > 0.5;
    sim->Command(command);
  }
  for (std::size_t w = 0; w < wrists; ++w) {
    EXPECT_GT(valid[w], 50) << "the object in hand " << w << " was never estimated: the augmentation path went untested";
  }
  EXPECT_EQ(host_allocations, 0) << resolver << ": the host's sensing allocated" << unexpected;
  EXPECT_EQ(estimator_allocations, 0) << resolver << ": the estimator allocated" << unexpected;
  EXPECT_EQ(controller_allocations, 0) << resolver << ": com_zmp allocated over " << ticks
                                       << " ticks; allocation sizes [bytes] per tick:" << unexpected;
}

TEST(Allocation, MecomTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom");
}

// The feed-forward variant (off by default) and the wrench-offset baseline, each on its own path.
TEST(Allocation, FeedForwardVariantTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"controller.com_zmp.augmentation_feedforward=0.2"});
}

TEST(Allocation, WrenchOffsetTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"controller.com_zmp.augmentation=false", "controller.com_zmp.reference=wrench_offset"});
}

TEST(Allocation, WholeBodyTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("whole_body");
}

// The DCM stabiliser through the same resolver, its references taken and the object augmented
// mid-count.
TEST(Allocation, DcmStabilizerTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"controller.type=dcm_stabilizer", "controller.dcm_stabilizer.start_time=0.02",
                      "controller.dcm_stabilizer.reference_window=0.01"});
}

// The walking controller with its defaults (the multibody correction, the deflection compensation,
// the nominal CoM height), on a pattern short enough that the count sees the first weight shift
// and the first single support, the swing leg moving, with the object augmented mid-count.
TEST(Allocation, DcmWalkingTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"controller.type=dcm_walking", "controller.dcm_walking.start_time=0.02",
                      "controller.dcm_walking.reference_window=0.01", "controller.dcm_walking.walk.start_time=0.01",
                      "controller.dcm_walking.walk.step_duration=0.15", "controller.dcm_walking.walk.end_time=0.1"});
}

// Both of Mahru's payload hands, each with its own load, estimator state and point mass.
TEST(Allocation, TwoHandsTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"plant.simbody_humanoid.hands=[wrist_right, wrist_left]",
                      "plant.simbody_humanoid.payloads=[{time: 0.03, duration: 0.05, name: box, mass: 1.0, action: load, "
                      "position: [0, 0, 0]}, {time: 0.04, duration: 0.05, name: ball, mass: 0.8, action: load, "
                      "hand: wrist_left}]"});
}

// The embedded Cartesian motion of an arm, with the null-space posture task of a 7-dof arm on JVRC-1.
TEST(Allocation, MecomTickWithCartesianArmsAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"controller.com_zmp.cartesian_arms=[left_arm]"});
  const std::string jvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";
  if (!std::filesystem::exists(jvrc1)) GTEST_SKIP() << "JVRC-1 not found: looked for " << jvrc1;
  CheckTick("mecom", {"plant.simbody_humanoid.model=" + jvrc1, "controller.com_zmp.cartesian_arms=[left_arm]"});
}

// The linear estimators' information-form and Kalman updates live in fixed-capacity storage.
TEST(Allocation, RecursiveLsTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"estimator.type=recursive_ls"});
}

TEST(Allocation, KalmanTickAllocatesNothing) {
  SKIP_WITHOUT_COUNTER();
  CheckTick("mecom", {"estimator.type=kalman"});
}

// The same with the bias, and with the inertia too, on a shaking wrist: there `recursive_ls` steps
// each sample into its solution between full solves (every direction seen after 1000 samples),
// which the Fig. 6 tick above, one pose of a hand whose bias is not yet told from the mass, does
// not reach. 2 kg, σ_f = 0.1 N, σ_n = 0.005 N·m, 1 kHz.
TEST(Allocation, LinearEstimatorsWithBiasUpdateWithoutAllocating) {
  SKIP_WITHOUT_COUNTER();
  std::vector<WristSample> samples;
  unsigned long long state = 5;
  const auto noise = [&state] {  // uniform of unit variance, from a 64-bit LCG: no allocation anywhere
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * std::sqrt(12.0);
  };
  RigidBodyInertia body;
  body.mass = 2.0;
  body.com = Eigen::Vector3d(0.02, -0.02, -0.2);
  for (int k = 0; k < 1500; ++k) {
    const double t = 0.001 * k;
    WristSample s = testing::ShakingWristMotion(t);
    s.wrench = CalcBodyWrench(body, s);
    for (int i = 0; i < 3; ++i) {
      s.wrench.force[i] += 0.1 * noise();
      s.wrench.torque[i] += 0.005 * noise();
    }
    samples.push_back(s);
  }
  for (const std::string type : {"recursive_ls", "kalman"}) {
    for (const std::string yaml : {"{estimate_bias: true, tool: {source: none}}",
                                   "{estimate_bias: true, estimate_inertia: true, tool: {source: none}}"}) {
      const auto& entry = GetRegistry<PayloadEstimator>().Get(type);
      const std::any config = entry.read_config(ConfigSource("<test>"), YAML::Load(yaml), "estimator." + type);
      const auto estimator = CreateComponent(entry, config, BuildContext{});
      auto st = estimator->AllocateState(RunContext{});
      for (std::size_t k = 0; k < 1000; ++k) estimator->Update(EstimatorInput{samples[k], nullptr}, *st);
      AllocationCounter counter;
      for (std::size_t k = 1000; k < samples.size(); ++k) estimator->Update(EstimatorInput{samples[k], nullptr}, *st);
      EXPECT_EQ(counter.count(), 0) << type << " " << yaml << ": " << Sizes(counter);
    }
  }
}

}  // namespace
}  // namespace counterpoise

