// The per-run state of a component, and what it is allocated from: one pattern for every kind.
//
// A plant, an estimator and a controller are each built once from their validated config and are
// then const. Everything that changes during a run lives in the object AllocateState(run) returns:
// a plant's is its PlantSimulation, an estimator's serves one wrist sensor, a controller's one run.
#pragma once

#include "core/framework/random.h"
#include "core/framework/types.h"

namespace counterpoise {

/// Per-run mutable state of a component; each component defines its own subclass.
class ComponentState {
 public:
  virtual ~ComponentState() = default;
  template <class T>
  T& As() { return dynamic_cast<T&>(*this); }
  template <class T>
  const T& As() const { return dynamic_cast<const T&>(*this); }
};

/// What a run gives a component when it allocates its state.
struct RunContext {
  /// The run's seeded streams: a component draws on substreams named after what it draws for.
  const RandomStreams* random = nullptr;
  /// The run's first sensor reading; null for the plant, which makes it, and offline.
  const SensorSnapshot* first = nullptr;
  /// The wrist sensor this state serves (an estimator's), index into PlantInfo::wrist_sensors.
  int wrist = 0;
};

/// What an estimator or a controller needs beyond sensor readings, as it declares it: the host
/// (runner, offline tools) acts on this, never on a list of component names.
struct Needs {
  /// An oracle: it reads GroundTruth, and every result folder that uses it says so in its
  /// manifest (`ground_truth_used_by`).
  bool ground_truth = false;
  /// Wrist samples with their motion (a, ω, α): a log without those columns is refused.
  bool motion = false;
};

}  // namespace counterpoise
