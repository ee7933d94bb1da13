#include "core/experiment/metrics.h"

#include <algorithm>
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

std::vector<double> MovingAverage(const Trace& trace, int column, double window) {
  const int t = trace.Get("t");
  std::vector<double> out(trace.rows());
  double sum = 0.0;
  std::size_t first = 0;
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    sum += trace.at(r, column);
    while (trace.at(r, t) - trace.at(first, t) > window + 1e-12) sum -= trace.at(first++, column);
    out[r] = sum / static_cast<double>(r - first + 1);
  }
  return out;
}

ScheduleWindows CalcScheduleWindows(const std::vector<PayloadEventInfo>& events, double duration) {
  ScheduleWindows w;
  if (duration < w.reference_end) {
    w.reference_start = 0.0;
    w.reference_end = 0.0;
  }
  double first_unload = duration, last_load_end = -1.0;
  for (const auto& e : events) {
    if (!e.load && e.time < first_unload) first_unload = e.time;
    w.transients.emplace_back(e.time, e.time + e.duration + 1.0);
  }
  for (const auto& e : events) {
    if (e.load && e.time < first_unload) last_load_end = std::max(last_load_end, e.time + e.duration);
  }
  if (last_load_end >= 0 && last_load_end < first_unload) {
    w.has_plateau = true;
    w.plateau_end = first_unload;
    w.plateau_start = std::max(last_load_end, first_unload - 2.0);
  }
  return w;
}

namespace {

bool InTransient(const ScheduleWindows& w, double t) {
  for (const auto& [a, b] : w.transients) {
    if (t >= a && t < b) return true;
  }
  return false;
}

struct Planar {
  int x = -1, y = -1;
  bool ok() const { return x >= 0 && y >= 0; }
};

Planar Columns(const Trace& trace, const std::string& prefix) {
  return {trace.Find(prefix + "_x"), trace.Find(prefix + "_y")};
}

}  // namespace

nlohmann::json ComputeMetrics(const Trace& trace, const PlantStatus& status, const PlantInfo& plant,
                              double duration) {
  nlohmann::json metrics;
  metrics["outcome"] = ToString(status.outcome);
  metrics["outcome_time_s"] = status.t;
  if (!status.message.empty()) metrics["outcome_message"] = status.message;
  metrics["logged_rows"] = trace.rows();
  if (trace.rows() == 0) return metrics;

  const int t = trace.Get("t");
  const ScheduleWindows w = CalcScheduleWindows(plant.payload_events, duration);
  auto reference = [&](const Planar& c) {
    if (w.reference_end <= 0) return Eigen::Vector2d(trace.at(0, c.x), trace.at(0, c.y));
    return Eigen::Vector2d(MeanOver(trace, c.x, w.reference_start, w.reference_end),
                           MeanOver(trace, c.y, w.reference_start, w.reference_end));
  };
  const double count_from = std::min(1.0, duration);

  auto deviations = [&](const std::vector<double>& xs, const std::vector<double>& ys,
                        const Eigen::Vector2d& ref, const std::string& name) {
    double all = 0.0, steady = 0.0;
    for (std::size_t r = 0; r < trace.rows(); ++r) {
      const double time = trace.at(r, t);
      if (time < count_from) continue;
      const double d = std::hypot(xs[r] - ref.x(), ys[r] - ref.y());
      all = std::max(all, d);
      if (!InTransient(w, time)) steady = std::max(steady, d);
    }
    metrics[name + "_deviation_max_m"] = all;
    if (!plant.payload_events.empty()) metrics[name + "_deviation_steady_max_m"] = steady;
  };
  auto column = [&](int c) {
    std::vector<double> v(trace.rows());
    for (std::size_t r = 0; r < trace.rows(); ++r) v[r] = trace.at(r, c);
    return v;
  };

  const Planar com = Columns(trace, "true_com"), zmp = Columns(trace, "zmp"),
               pelvis = Columns(trace, "true_pelvis"), basket = Columns(trace, "true_basket");
  if (com.ok()) deviations(column(com.x), column(com.y), reference(com), "com");
  if (zmp.ok()) {
    deviations(MovingAverage(trace, zmp.x, 0.02), MovingAverage(trace, zmp.y, 0.02), reference(zmp), "zmp");
    const Eigen::Vector2d ref = reference(zmp);
    const Eigen::Vector2d last(MeanOver(trace, zmp.x, duration - 2.0, duration),
                               MeanOver(trace, zmp.y, duration - 2.0, duration));
    if (!plant.payload_events.empty()) metrics["zmp_return_error_m"] = (last - ref).norm();
  }

  if (com.ok() && basket.ok() && w.has_plateau) {
    Eigen::Vector2d u(trace.at(0, basket.x) - trace.at(0, com.x), trace.at(0, basket.y) - trace.at(0, com.y));
    if (u.norm() > 1e-9) {
      u.normalize();
      metrics["load_direction"] = {u.x(), u.y()};
      auto shift = [&](const Planar& c, const std::string& name) {
        if (!c.ok()) return;
        const Eigen::Vector2d plateau(MeanOver(trace, c.x, w.plateau_start, w.plateau_end),
                                      MeanOver(trace, c.y, w.plateau_start, w.plateau_end));
        metrics[name + "_shift_toward_load_plateau_m"] = (plateau - reference(c)).dot(u);
      };
      shift(com, "com");
      shift(zmp, "zmp");
      shift(pelvis, "pelvis");
    }
  }
  return metrics;
}

}  // namespace counterpoise
