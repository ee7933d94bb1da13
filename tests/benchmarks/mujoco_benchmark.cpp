// The humanoid plant side by side with MuJoCo 2.2.2 on the same robot and task, in one executable:
// the Fig. 6 experiment as `counterpoise run` runs it, against MuJoCo standing the same URDF in the
// same posture with a position servo per joint (the description's kp, its kd as joint damping),
// targets written at every 1 ms step, four 5 mm spheres at each sole's corners on a floor plane,
// and the largest load of Fig. 6 (3.5 kg, 34.3 N) ramped onto the basket over 3-3.5 s. MuJoCo runs
// with its Euler integrator and with its implicit one (velocity-dependent forces implicit). The
// last lines print each real-time factor and MuJoCo's over this plant's.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/experiment/runner.h"
#include "core/model/model_description.h"

namespace counterpoise {
namespace {

constexpr double kDuration = 32.0;  // Fig. 6
constexpr double kStep = 1e-3;      // MuJoCo's step and the control period
constexpr double kLoad = 3.5 * 9.81;
// MuJoCo averages the solref of the two geoms in contact: 5 ms on both gives stiff feet. Its
// default of 20 ms lets the robot rock on its soles at about 2 Hz.
constexpr const char* kSolref = "0.005 1";

std::map<std::string, double>& RealTimeFactors() {
  static std::map<std::string, double> rtf;
  return rtf;
}

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The URDF as MJCF with the root on a free joint (MuJoCo's URDF import welds it to the world),
// the floor, the sole spheres and the position servos added.
struct MujocoHumanoid {
  RobotModel model = LoadRobotModel("mahru");
  mjModel* m = nullptr;
  int basket = -1;
  Eigen::Vector3d basket_point = Eigen::Vector3d::Zero();
  std::vector<int> qpos;  // MuJoCo qpos index of each actuated joint

  MujocoHumanoid() {
    std::string urdf = ReadFile(model.robot.source);
    urdf.insert(urdf.find('>', urdf.find("<robot")) + 1,
                "\n<mujoco><compiler discardvisual=\"true\" fusestatic=\"false\"/></mujoco>\n");
    const auto dir = std::filesystem::temp_directory_path();
    const std::string urdf_path = (dir / "counterpoise_mujoco_benchmark.urdf").string();
    const std::string xml_path = (dir / "counterpoise_mujoco_benchmark.xml").string();
    std::ofstream(urdf_path) << urdf;
    char error[1000] = "";
    mjModel* fixed = mj_loadXML(urdf_path.c_str(), nullptr, error, sizeof(error));
    if (fixed == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the URDF: ") + error);
    mj_saveLastXML(xml_path.c_str(), fixed, error, sizeof(error));
    mj_deleteModel(fixed);
    std::string xml = ReadFile(xml_path);
    auto insert_in_body = [&](const std::string& body, const std::string& text) {
      const auto at = xml.find("<body name=\"" + body + "\"");
      if (at == std::string::npos) throw std::runtime_error("MuJoCo's model has no body " + body);
      xml.insert(xml.find('>', at) + 1, text);
    };
    insert_in_body(model.robot.links[model.robot.root_link].name, "<freejoint/>");
    for (const FootDescription& foot : model.description.feet) {
      std::ostringstream spheres;
      for (const Eigen::Vector3d& p : foot.sole_points) {
        // The sphere's lowest point at the sole point, as the plant's contact points are.
        spheres << "<geom type=\"sphere\" size=\"0.005\" solref=\"" << kSolref << "\" pos=\"" << p.x() << ' '
                << p.y() << ' ' << p.z() + 0.005 << "\"/>";
      }
      insert_in_body(foot.link, spheres.str());
    }
    const auto world = xml.find('>', xml.find("<worldbody")) + 1;
    xml.insert(world, std::string("<geom name=\"floor\" type=\"plane\" size=\"10 10 0.1\" solref=\"") + kSolref +
                          "\"/>");
    std::ostringstream actuators;
    actuators << "<actuator>";
    for (int j : model.robot.actuated) {
      const std::string& name = model.robot.joints[j].name;
      const ServoGains* gains = FindServoGains(model.description, name);
      actuators << "<position joint=\"" << name << "\" kp=\"" << gains->kp << "\" forcelimited=\"true\" forcerange=\""
                << -gains->torque_limit << ' ' << gains->torque_limit << "\"/>";
    }
    actuators << "</actuator>";
    xml.insert(xml.rfind("</mujoco>"), actuators.str());
    std::ofstream(xml_path) << xml;
    m = mj_loadXML(xml_path.c_str(), nullptr, error, sizeof(error));
    std::remove(urdf_path.c_str());
    std::remove(xml_path.c_str());
    if (m == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the model: ") + error);
    m->opt.timestep = kStep;
    for (int j : model.robot.actuated) {
      const std::string& name = model.robot.joints[j].name;
      const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      qpos.push_back(m->jnt_qposadr[id]);
      m->dof_damping[m->jnt_dofadr[id]] = FindServoGains(model.description, name)->kd;
    }
    basket = mj_name2id(m, mjOBJ_BODY, model.description.payload_hands[0].link.c_str());
    basket_point = model.description.payload_hands[0].basket;
  }
  ~MujocoHumanoid() { mj_deleteModel(m); }
};

MujocoHumanoid& Humanoid() {
  static MujocoHumanoid h;
  return h;
}

void BM_CounterpoiseFig6(benchmark::State& bench) {
  const ExperimentConfig config =
      LoadExperiment(std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/paper/fig6_control_augmentation.yaml", {});
  const auto out = std::filesystem::temp_directory_path() / "counterpoise_mujoco_benchmark_fig6";
  for (auto _ : bench) {
    const double cpu0 = CpuSeconds();
    const RunSummary summary = RunExperiment(config, {out, true, "", false});
    const double cpu = CpuSeconds() - cpu0;
    if (summary.outcome != Outcome::kCompleted) bench.SkipWithError(summary.message.c_str());
    bench.counters["real_time_factor_cpu"] = config.duration / cpu;
    RealTimeFactors()["counterpoise"] = config.duration / cpu;
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_CounterpoiseFig6)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_MujocoStanding(benchmark::State& bench, mjtIntegrator integrator, const std::string& name) {
  MujocoHumanoid& h = Humanoid();
  h.m->opt.integrator = integrator;
  mjData* d = mj_makeData(h.m);
  const Eigen::VectorXd posture = InitialPosture(h.model);
  const Pose root = CalcStandingRootPose(h.model, posture);
  const Eigen::Quaterniond orientation(root.rotation);
  const int steps = static_cast<int>(std::lround(kDuration / kStep));
  for (auto _ : bench) {
    mj_resetData(h.m, d);
    for (int i = 0; i < 3; ++i) d->qpos[i] = root.translation[i];
    d->qpos[3] = orientation.w();
    d->qpos[4] = orientation.x();
    d->qpos[5] = orientation.y();
    d->qpos[6] = orientation.z();
    for (int i = 0; i < posture.size(); ++i) d->qpos[h.qpos[i]] = posture[i];
    mj_forward(h.m, d);
    const double start_height = d->qpos[2];
    const double cpu0 = CpuSeconds();
    for (int k = 0; k < steps; ++k) {
      const double t = d->time;
      for (int i = 0; i < posture.size(); ++i) d->ctrl[i] = posture[i];
      mju_zero(d->qfrc_applied, h.m->nv);
      const double load = kLoad * std::clamp((t - 3.0) / 0.5, 0.0, 1.0);
      if (load > 0) {
        mjtNum force[3] = {0, 0, -load}, torque[3] = {0, 0, 0}, point[3];
        const mjtNum* R = d->xmat + 9 * h.basket;
        for (int r = 0; r < 3; ++r) {
          point[r] = d->xpos[3 * h.basket + r];
          for (int c = 0; c < 3; ++c) point[r] += R[3 * r + c] * h.basket_point[c];
        }
        mj_applyFT(h.m, d, force, torque, point, h.basket, d->qfrc_applied);
      }
      mj_step(h.m, d);
    }
    const double cpu = CpuSeconds() - cpu0;
    if (!(std::abs(d->qpos[2] - start_height) < 0.05)) bench.SkipWithError("the MuJoCo robot did not stand");
    bench.counters["real_time_factor_cpu"] = kDuration / cpu;
    bench.counters["pelvis_drop_mm"] = 1e3 * (start_height - d->qpos[2]);
    RealTimeFactors()[name] = kDuration / cpu;
  }
  mj_deleteData(d);
}
BENCHMARK_CAPTURE(BM_MujocoStanding, euler, mjINT_EULER, std::string("mujoco_euler"))
    ->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_MujocoStanding, implicit, mjINT_IMPLICIT, std::string("mujoco_implicit"))
    ->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace counterpoise

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The last repetition of each (CPU time, one core).
  auto& rtf = counterpoise::RealTimeFactors();
  for (const auto& [name, value] : rtf) std::printf("real-time factor (CPU) %-16s %6.1f\n", name.c_str(), value);
  if (rtf.count("counterpoise")) {
    for (const char* name : {"mujoco_euler", "mujoco_implicit"}) {
      if (rtf.count(name)) {
        std::printf("counterpoise / %-16s %6.2f\n", name, rtf["counterpoise"] / rtf[name]);
      }
    }
  }
  return 0;
}
