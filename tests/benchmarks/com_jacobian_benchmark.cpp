// CoM and 3×n CoM Jacobian, forward kinematics included, on the default model: Counterpoise's
// O(n) subtree recursion against MuJoCo 2.2.2 (mj_kinematics, mj_comPos, mj_jacSubtreeCom) on the
// same URDF, in the same executable. MuJoCo's URDF import gets a floating root joint added, or it
// would merge the root link's mass into the world.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "core/model/kinematics.h"
#include "core/model/model_description.h"

namespace counterpoise {
namespace {

struct Setup {
  RobotModel model = LoadRobotModel("mahru");
  KinematicModel km{model.robot};
  Eigen::VectorXd q;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int root_body = -1;
  std::vector<int> dof;   // MuJoCo dof of each actuated joint
  std::vector<int> qpos;  // MuJoCo qpos index of each actuated joint

  Setup() {
    std::ifstream in(model.robot.source);
    std::stringstream text;
    text << in.rdbuf();
    std::string urdf = text.str();
    const std::string root = model.robot.links[model.robot.root_link].name;
    const auto robot_end = urdf.find('>', urdf.find("<robot"));
    urdf.insert(robot_end + 1, "\n<mujoco><compiler discardvisual=\"true\" fusestatic=\"false\"/></mujoco>\n");
    // The URDF import welds the root to the world: save it as MJCF, give the root a free joint,
    // load that.
    const std::string urdf_path = "/tmp/counterpoise_com_jacobian_benchmark.urdf";
    const std::string xml_path = "/tmp/counterpoise_com_jacobian_benchmark.xml";
    std::ofstream(urdf_path) << urdf;
    char error[1000] = "";
    mjModel* fixed = mj_loadXML(urdf_path.c_str(), nullptr, error, sizeof(error));
    if (fixed == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the URDF: ") + error);
    mj_saveLastXML(xml_path.c_str(), fixed, error, sizeof(error));
    mj_deleteModel(fixed);
    std::ifstream xml_in(xml_path);
    std::stringstream xml_text;
    xml_text << xml_in.rdbuf();
    std::string xml = xml_text.str();
    const auto body = xml.find("<body name=\"" + root + "\"");
    if (body == std::string::npos) throw std::runtime_error("MuJoCo's model has no body " + root);
    xml.insert(xml.find('>', body) + 1, "<freejoint/>");
    std::ofstream(xml_path) << xml;
    m = mj_loadXML(xml_path.c_str(), nullptr, error, sizeof(error));
    std::remove(urdf_path.c_str());
    std::remove(xml_path.c_str());
    if (m == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the model: ") + error);
    d = mj_makeData(m);
    root_body = mj_name2id(m, mjOBJ_BODY, root.c_str());
    for (int j : model.robot.actuated) {
      const int id = mj_name2id(m, mjOBJ_JOINT, model.robot.joints[j].name.c_str());
      dof.push_back(m->jnt_dofadr[id]);
      qpos.push_back(m->jnt_qposadr[id]);
    }
    std::mt19937_64 rng(7);
    q = InitialPosture(model);
    for (int i = 0; i < q.size(); ++i) q[i] += std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    // The root at the origin, unrotated, as in our model's base pose.
    mju_zero(d->qpos, m->nq);
    d->qpos[3] = 1.0;
    for (int i = 0; i < q.size(); ++i) d->qpos[qpos[i]] = q[i];
  }
  ~Setup() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

Setup& GetSetup() {
  static Setup setup;
  return setup;
}

void BM_CounterpoiseComJacobian(benchmark::State& bench) {
  Setup& s = GetSetup();
  KinematicData data(s.km);
  for (auto _ : bench) {
    UpdateKinematics(s.km, s.q, Pose(), &data);
    UpdateCenterOfMass(s.km, {}, &data);
    benchmark::DoNotOptimize(data.com_jacobian.data());
  }
}
BENCHMARK(BM_CounterpoiseComJacobian)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_MujocoComJacobian(benchmark::State& bench) {
  Setup& s = GetSetup();
  std::vector<mjtNum> jacp(3 * s.m->nv);
  for (auto _ : bench) {
    mj_kinematics(s.m, s.d);
    mj_comPos(s.m, s.d);
    mj_jacSubtreeCom(s.m, s.d, jacp.data(), s.root_body);
    benchmark::DoNotOptimize(jacp.data());
  }
}
BENCHMARK(BM_MujocoComJacobian)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The two must compute the same thing: print the largest differences once.
void ReportAgreement() {
  Setup& s = GetSetup();
  KinematicData data(s.km);
  UpdateKinematics(s.km, s.q, Pose(), &data);
  UpdateCenterOfMass(s.km, {}, &data);
  std::vector<mjtNum> jacp(3 * s.m->nv);
  mj_kinematics(s.m, s.d);
  mj_comPos(s.m, s.d);
  mj_jacSubtreeCom(s.m, s.d, jacp.data(), s.root_body);
  double com = 0, jac = 0;
  for (int r = 0; r < 3; ++r) {
    com = std::max(com, std::abs(s.d->subtree_com[3 * s.root_body + r] - data.com[r]));
    for (std::size_t i = 0; i < s.dof.size(); ++i) {
      jac = std::max(jac, std::abs(jacp[r * s.m->nv + s.dof[i]] - data.com_jacobian(r, static_cast<int>(i))));
    }
  }
  std::printf("model: %s, %d joints, %.3f kg (MuJoCo %.3f kg); largest difference to MuJoCo: CoM %.2e m, "
              "CoM Jacobian %.2e m/rad\n",
              s.model.robot.name.c_str(), s.km.num_joints(), data.mass, mj_getTotalmass(s.m), com, jac);
  // A quick interleaved timing for the ratio (the benchmarks below give the medians).
  auto time = [](auto&& f) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 20000; ++i) f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 20000;
  };
  double ours = 1e9, theirs = 1e9;
  for (int round = 0; round < 5; ++round) {
    ours = std::min(ours, time([&] {
      UpdateKinematics(s.km, s.q, Pose(), &data);
      UpdateCenterOfMass(s.km, {}, &data);
    }));
    theirs = std::min(theirs, time([&] {
      mj_kinematics(s.m, s.d);
      mj_comPos(s.m, s.d);
      mj_jacSubtreeCom(s.m, s.d, jacp.data(), s.root_body);
    }));
  }
  std::printf("best of 5 x 20000: Counterpoise %.2f us, MuJoCo %.2f us, MuJoCo / Counterpoise = %.2f\n",
              ours * 1e6, theirs * 1e6, theirs / ours);
}

}  // namespace
}  // namespace counterpoise

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  counterpoise::ReportAgreement();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
