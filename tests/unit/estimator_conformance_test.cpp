// The conformance suite every registered estimator runs (built-ins here; a plugin through
// `counterpoise evaluate-estimators NAME`): the same scenarios on the simulated robot, scored by the
// command line, checked against the accuracy targets.
#include <gtest/gtest.h>

#include <map>

#include "core/framework/registry.h"
#include "test_util.h"

namespace counterpoise {
namespace {

struct Row {
  double mass_pct, mass_kg, com_mm, converge_s, update_us;
};

TEST(EstimatorConformance, EveryEstimatorMeetsTheScenarioTargets) {
  std::vector<std::string> names;
  for (const auto& entry : GetRegistry<PayloadEstimator>().entries()) {
    if (entry.origin == "built-in") names.push_back(entry.name);
  }
  const auto dir = testing::FreshDir("evaluate");
  std::string command = std::string(COUNTERPOISE_CLI) + " evaluate-estimators";
  for (const auto& n : names) command += " " + n;
  const auto result = testing::RunCommand(command + " --out " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::cout << result.output;

  // scenario,estimator,mass_error_pct,mass_error_kg,com_error_mm,converge_s,update_us
  std::map<std::pair<std::string, std::string>, Row> table;
  std::ifstream in(dir / "estimators.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string scenario, estimator, cell;
    std::getline(s, scenario, ',');
    std::getline(s, estimator, ',');
    double v[5];
    for (double& x : v) {
      std::getline(s, cell, ',');
      x = std::stod(cell);
    }
    table[{scenario, estimator}] = {v[0], v[1], v[2], v[3], v[4]};
  }
  for (const auto& name : names) {
    if (name == "none") continue;  // the ablation baseline estimates nothing by design
    SCOPED_TRACE("estimator " + name);
    for (const char* scenario : {"static_0.5kg", "static_2kg", "static_5kg", "bias_tare"}) {
      const Row& r = table.at({scenario, name});
      EXPECT_LE(r.mass_pct, 1.0) << scenario << ": mass error " << r.mass_pct << " % > 1 %";
      EXPECT_LE(r.com_mm, 5.0) << scenario << ": CoM error " << r.com_mm << " mm > 5 mm";
    }
    const Row& load = table.at({"load_step", name});
    EXPECT_LE(load.converge_s, 0.2) << "within 2 % of the new mass " << load.converge_s << " s after the load";
    const Row& unload = table.at({"unload", name});
    EXPECT_LE(unload.converge_s, 0.2) << "within 0.02 kg of zero " << unload.converge_s << " s after the unload";
    EXPECT_TRUE(std::isfinite(table.at({"fast_shaking", name}).mass_kg)) << "fast shaking scored";
  }
  // The recordings made from first principles (docs/estimators.md): every estimator with an
  // estimate_bias key, run with it on, gets the mass within 0.5 % and the observed CoM axes within
  // 2 mm.
  for (const auto& entry : GetRegistry<PayloadEstimator>().entries()) {
    if (entry.origin != "built-in") continue;
    bool has_bias = false;
    for (const auto& k : entry.list_keys()) has_bias |= k.key == "estimate_bias";
    if (!has_bias) continue;
    SCOPED_TRACE("estimator " + entry.name);
    for (const char* recording : {"poses_1Hz_bias", "poses_1kHz_bias", "poses_1Hz_drift", "poses_1kHz_drift"}) {
      const Row& r = table.at({recording, entry.name});
      EXPECT_LE(r.mass_pct, 0.5) << recording << ": mass error " << r.mass_pct << " % > 0.5 %";
      EXPECT_LE(r.com_mm, 2.0) << recording << ": observed CoM error " << r.com_mm << " mm > 2 mm";
    }
  }
  // The motion-aware fits must also hold up while the wrist shakes.
  for (const char* name : {"ceres_inertial", "recursive_ls", "kalman"}) {
    const Row& shaking = table.at({"fast_shaking", name});
    EXPECT_LE(shaking.mass_pct, 2.0) << name << ", fast shaking: mass error " << shaking.mass_pct << " % > 2 %";
    EXPECT_LE(shaking.com_mm, 10.0) << name << ", fast shaking: CoM error " << shaking.com_mm << " mm > 10 mm";
  }
}

}  // namespace
}  // namespace counterpoise
