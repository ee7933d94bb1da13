#include "core/metrics.h"

#include <cmath>
#include <limits>

namespace counterpoise {

double MeanOver(const Trace& trace, int column, double t0, double t1) {
  const int t = trace.Get("t");
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    const double time = trace.at(r, t);
    if (time >= t0 && time <= t1) {
      sum += trace.at(r, column);
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

double MaxDistanceFrom(const Trace& trace, int x, int y, double ref_x, double ref_y, double t0) {
  const int t = trace.Get("t");
  double largest = 0.0;
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    if (trace.at(r, t) < t0) continue;
    largest = std::max(largest, std::hypot(trace.at(r, x) - ref_x, trace.at(r, y) - ref_y));
  }
  return largest;
}

namespace {

// Reference of a quantity: its mean over the first stretch of quiet standing. Short runs (the
// examples) fall back to their first sample.
void AddDeviation(const Trace& trace, const char* x_name, const char* y_name, const char* metric,
                  double duration, nlohmann::json* metrics) {
  const int x = trace.Find(x_name), y = trace.Find(y_name);
  if (x < 0 || y < 0 || trace.rows() == 0) return;
  double ref_x = trace.at(0, x), ref_y = trace.at(0, y);
  if (duration >= 2.5) {
    ref_x = MeanOver(trace, x, 1.0, 2.5);
    ref_y = MeanOver(trace, y, 1.0, 2.5);
  }
  (*metrics)[metric] = MaxDistanceFrom(trace, x, y, ref_x, ref_y);
}

}  // namespace

nlohmann::json ComputeMetrics(const Trace& trace, const PlantStatus& status, double duration) {
  nlohmann::json metrics;
  metrics["outcome"] = ToString(status.outcome);
  metrics["outcome_time_s"] = status.t;
  if (!status.message.empty()) metrics["outcome_message"] = status.message;
  metrics["logged_rows"] = trace.rows();
  AddDeviation(trace, "true_com_x", "true_com_y", "com_deviation_max_m", duration, &metrics);
  AddDeviation(trace, "zmp_x", "zmp_y", "zmp_deviation_max_m", duration, &metrics);
  return metrics;
}

}  // namespace counterpoise
