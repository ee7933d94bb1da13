// Experiment metrics, computed once from a run's trace (docs/config.md lists them).
#pragma once

#include <nlohmann/json.hpp>

#include "core/plant.h"
#include "core/trace.h"

namespace counterpoise {

/// Mean of `column` over rows with t0 <= t <= t1; NaN when there are none.
double MeanOver(const Trace& trace, int column, double t0, double t1);

/// Largest horizontal distance of (x, y) from `reference` over rows with t >= t0.
double MaxDistanceFrom(const Trace& trace, int x, int y, double ref_x, double ref_y, double t0 = 0.0);

/// The metrics of a run: its outcome, and every metric whose trace columns the run has.
nlohmann::json ComputeMetrics(const Trace& trace, const PlantStatus& status, double duration);

}  // namespace counterpoise
