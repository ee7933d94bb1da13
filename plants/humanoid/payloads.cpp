// The payloads: see payloads.h.
#include "plants/humanoid/payloads.h"

#include <algorithm>
#include <map>

#include "plants/humanoid/simbody_eigen.h"

namespace counterpoise::humanoid {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

class SupportForce : public SimTK::Force::Custom::Implementation {
 public:
  SupportForce(const std::vector<PayloadBody>* payloads, double gravity)
      : payloads_(payloads), gravity_(gravity) {}
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<Vec3>&, SimTK::Vector&) const override {
    for (const auto& p : *payloads_) {
      const double support = p.Support(state.getTime());
      if (support <= 0 || !p.Held(state)) continue;
      p.body.applyBodyForce(state, SimTK::SpatialVec(Vec3(0), Vec3(0, 0, support * p.mass * gravity_)),
                            body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  const std::vector<PayloadBody>* payloads_;  // owned by the plant, which outlives its system
  double gravity_;
};

}  // namespace

std::string CheckSchedule(const std::vector<PayloadEventConfig>& events) {
  std::map<std::string, double> held_since;  // name -> end of its load
  double last = -1.0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& e = events[i];
    const std::string where = "event " + std::to_string(i) + " ('" + e.name + "')";
    if (e.time < last) return "events in time order, but " + where + " comes before the one above it";
    last = e.time;
    const bool held = held_since.count(e.name) > 0;
    if (e.action == "load" && held) return "each object loaded once before it is unloaded; " + where + " is already held";
    if (e.action == "unload" && !held) return "an unload of an object that is held; " + where + " is not";
    if (e.action == "unload" && e.time < held_since[e.name]) {
      return "an unload after its load has finished; " + where + " starts before that";
    }
    if (e.action == "load") held_since[e.name] = e.time + e.duration;
    else held_since.erase(e.name);
  }
  return {};
}

double PayloadBody::Support(double t) const {
  for (const auto& e : timeline) {
    if (e.duration <= 0 || t < e.time || t >= e.time + e.duration) continue;
    const double s = SmoothStep((t - e.time) / e.duration);
    return e.load ? 1.0 - s : s;
  }
  return 0.0;
}

void AddPayloads(const HumanoidConfig& config, const RobotModel& model, const std::vector<Sensor>& sensors,
                 const std::vector<SimTK::MobilizedBody>& link_body, const BuildContext& context,
                 SimTK::Force::Gravity& gravity, std::vector<PayloadHand>* hands, std::vector<PayloadBody>* payloads,
                 std::vector<PayloadEventInfo>* events) {
  const std::vector<HandDescription>& described = model.description.payload_hands;
  std::vector<std::string> names = config.hands;
  if (names.empty() && !described.empty()) names.push_back(described.front().sensor);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto hand = std::find_if(described.begin(), described.end(),
                                   [&](const HandDescription& h) { return h.sensor == names[i]; });
    std::string known;
    for (const auto& h : described) known += (known.empty() ? "" : ", ") + h.sensor;
    if (hand == described.end()) {
      context.Fail("hands[" + std::to_string(i) + "]", "a payload hand of the model (" + (known.empty() ? "none" : known) + ")",
                   "'" + names[i] + "'");
    }
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) != names.begin() + static_cast<std::ptrdiff_t>(i)) {
      context.Fail("hands[" + std::to_string(i) + "]", "each hand once", "'" + names[i] + "' again");
    }
    PayloadHand h;
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      if (sensors[s].name == hand->sensor) h.sensor = static_cast<int>(s);
    }
    h.basket_body = link_body[model.robot.FindLink(hand->link)];
    h.basket_point = ToSimTK(hand->basket);
    hands->push_back(h);
  }
  for (std::size_t i = 0; i < config.payloads.size(); ++i) {
    const PayloadEventConfig& e = config.payloads[i];
    const std::string where = "payloads[" + std::to_string(i) + "].hand";
    const auto named = e.hand.empty() ? names.begin() : std::find(names.begin(), names.end(), e.hand);
    if (named == names.end()) {
      std::string in_use;
      for (const auto& n : names) in_use += (in_use.empty() ? "" : ", ") + n;
      context.Fail(where, "one of the hands in use (" + (in_use.empty() ? "none" : in_use) + ")", "'" + e.hand + "'");
    }
    const std::size_t hand = static_cast<std::size_t>(named - names.begin());
    auto it = std::find_if(payloads->begin(), payloads->end(), [&](const PayloadBody& p) { return p.name == e.name; });
    if (it == payloads->end()) {
      PayloadBody p;
      p.name = e.name;
      p.hand = hand;
      p.mass = e.mass;
      p.station = (*hands)[hand].basket_point + ToSimTK(e.position);
      const double r = 0.04;  // a small solid ball: its own inertia hardly matters
      SimTK::Body::Rigid body(SimTK::MassProperties(e.mass, Vec3(0), e.mass * SimTK::UnitInertia::sphere(r)));
      p.body = SimTK::MobilizedBody::Free((*hands)[hand].basket_body, Transform(p.station), body, Transform());
      gravity.setDefaultBodyIsExcluded(p.body.getMobilizedBodyIndex(), true);
      payloads->push_back(p);
      it = payloads->end() - 1;
    } else if (it->hand != hand) {
      context.Fail(where, "'" + names[it->hand] + "', the hand that holds '" + e.name + "'", "'" + names[hand] + "'");
    }
    it->timeline.push_back({e.time, e.duration, e.action == "load"});
    events->push_back({e.name, static_cast<int>(hand), e.time, e.duration, it->mass, e.action == "load"});
  }
}

void AddSupportForce(SimTK::GeneralForceSubsystem& forces, const std::vector<PayloadBody>* payloads, double gravity) {
  SimTK::Force::Custom(forces, new SupportForce(payloads, gravity));
}

std::vector<PayloadSwitch> PayloadSwitches(const std::vector<PayloadBody>& payloads) {
  std::vector<PayloadSwitch> switches;
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    for (const auto& e : payloads[i].timeline) {
      switches.push_back({e.load ? e.time : e.time + e.duration, i, e.load});
    }
  }
  std::stable_sort(switches.begin(), switches.end(),
                   [](const PayloadSwitch& a, const PayloadSwitch& b) { return a.time < b.time; });
  return switches;
}

void SwitchPayload(const PayloadBody& p, bool load, const SimTK::MultibodySystem& system,
                   const SimTK::Force::Gravity& gravity, double tolerance, SimTK::State& state) {
  system.realize(state, SimTK::Stage::Model);
  if (load) {
    // Into the basket: at its place there, moving with it (locking zeroes the relative speed).
    p.body.setQToFitTransform(state, Transform());
    p.body.lock(state, SimTK::Motion::Position);
  } else {
    // Out of it: unlocked it keeps the basket's velocity of this instant and floats off.
    p.body.unlock(state);
  }
  gravity.setBodyIsExcluded(state, p.body.getMobilizedBodyIndex(), !load);
  system.realize(state, SimTK::Stage::Instance);
  system.project(state, tolerance);
}

}  // namespace counterpoise::humanoid
