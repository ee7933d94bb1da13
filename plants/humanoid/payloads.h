// The payloads: the hands in use with their baskets, the payload bodies, the placing hand's
// fading support, and loading and unloading at run time. Separate because it changes with how an
// object gets into a basket and out of it, not with the robot's tree, its servos or its sensors.
#pragma once

#include <Simbody.h>

#include <string>
#include <vector>

#include "core/framework/types.h"
#include "core/framework/registry.h"
#include "core/model/model_description.h"
#include "plants/humanoid/humanoid_config.h"
#include "plants/humanoid/sensors.h"

namespace counterpoise::humanoid {

struct PayloadTimeline {
  double time = 0, duration = 0;
  bool load = true;
};

struct PayloadBody {
  std::string name;
  std::size_t hand = 0;  // index into the plant's hands
  double mass = 0;
  SimTK::Vec3 station{0};  // in the basket link's frame
  // A Free mobilizer on the basket link, so that an object in the basket is part of the tree
  // rather than a constraint: locked, it rides rigidly in the basket; unlocked and excluded from
  // gravity, nothing acts on it and it floats off without acting on the robot (a free child
  // passes no force to its parent), which is how an object out of the basket is modelled.
  SimTK::MobilizedBody body;
  std::vector<PayloadTimeline> timeline;

  bool Held(const SimTK::State& state) const { return body.isLocked(state); }

  // Fraction of the weight a placing (or lifting) hand carries at t: 1 → 0 while loading,
  // 0 → 1 while unloading, 0 otherwise.
  double Support(double t) const;
};

// A payload hand in use: its wrist sensor and where its payloads sit.
struct PayloadHand {
  int sensor = -1;  // index into the plant's sensors
  SimTK::MobilizedBody basket_body;
  SimTK::Vec3 basket_point{0};  // in the basket link's frame
};

/// The payload hands in use (config.hands, or the model's first) into `hands`, and the payload
/// bodies of their schedule into `payloads`, out of the basket (floating, weightless) until an
/// event puts them in; each event into `events`.
void AddPayloads(const HumanoidConfig& config, const RobotModel& model, const std::vector<Sensor>& sensors,
                 const std::vector<SimTK::MobilizedBody>& link_body, const BuildContext& context,
                 SimTK::Force::Gravity& gravity, std::vector<PayloadHand>* hands, std::vector<PayloadBody>* payloads,
                 std::vector<PayloadEventInfo>* events);

/// Adds the hand that places or lifts an object: an upward force on the payload that fades.
/// `payloads` must outlive the system.
void AddSupportForce(SimTK::GeneralForceSubsystem& forces, const std::vector<PayloadBody>* payloads, double gravity);

/// When a payload goes into its basket (a load's start) or leaves it (an unload's end).
struct PayloadSwitch {
  double time;
  std::size_t payload;
  bool load;
};

/// Every payload's switches, in time order.
std::vector<PayloadSwitch> PayloadSwitches(const std::vector<PayloadBody>& payloads);

/// Puts `payload` into its basket or takes it out, projecting the state back onto the constraints
/// to `tolerance`; the integrator must restart at Stage::Instance after it.
void SwitchPayload(const PayloadBody& payload, bool load, const SimTK::MultibodySystem& system,
                   const SimTK::Force::Gravity& gravity, double tolerance, SimTK::State& state);

}  // namespace counterpoise::humanoid
