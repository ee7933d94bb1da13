#include "core/experiment/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/support_polygon.h"

namespace counterpoise {
namespace {

// A foot's sole is in the support polygon while the foot carries more than this share of the
// floor's total normal force: a foot on its way up or down, touching with a few newtons, is not
// support yet. The whole sole counts, as it bounds where the ZMP can go while the foot rolls on an
// edge.
constexpr double kSupportShare = 0.05;

}  // namespace

void MetricSeries::Append(double time, const Zmp& measured, const GroundTruth& truth,
                          const Eigen::Vector2d* com_ref) {
  t.push_back(time);
  zmp.push_back(measured.position);
  com.push_back(truth.com.head<2>());
  base.push_back(truth.base_position.head<2>());
  if (!truth.hands.empty()) basket.push_back(truth.hands.front().basket.head<2>());
  if (!truth.soles.empty()) {
    std::vector<double> foot_force;
    double total = 0.0;
    for (const SoleContact& c : truth.soles) {
      if (c.foot >= static_cast<int>(foot_force.size())) foot_force.resize(c.foot + 1, 0.0);
      foot_force[c.foot] += std::max(0.0, c.normal_force);
      total += std::max(0.0, c.normal_force);
    }
    std::vector<Eigen::Vector2d> carrying, centre(foot_force.size(), Eigen::Vector2d::Zero());
    std::vector<int> points(foot_force.size(), 0);
    for (const SoleContact& c : truth.soles) {
      if (foot_force[c.foot] > kSupportShare * total) carrying.push_back(c.point);
      centre[c.foot] += c.point;
      ++points[c.foot];
    }
    std::vector<bool> loaded(foot_force.size());
    for (std::size_t f = 0; f < foot_force.size(); ++f) {
      if (points[f] > 0) centre[f] /= points[f];
      loaded[f] = foot_force[f] > kSupportShare * total;
    }
    support.push_back(ConvexHull(std::move(carrying)));
    foot_centre.push_back(std::move(centre));
    foot_carrying.push_back(std::move(loaded));
  }
  com_reference.push_back(com_ref != nullptr ? *com_ref : Eigen::Vector2d::Constant(std::nan("")));
}

double MeanOver(const std::vector<double>& t, const std::vector<double>& values, double t0, double t1) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t r = 0; r < t.size(); ++r) {
    const double time = t[r];
    if (time >= t0 && time <= t1) {
      sum += values[r];
      ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> MovingAverage(const std::vector<double>& t, const std::vector<double>& values, double window) {
  std::vector<double> out(t.size());
  double sum = 0.0;
  std::size_t first = 0;
  for (std::size_t r = 0; r < t.size(); ++r) {
    sum += values[r];
    while (t[r] - t[first] > window + 1e-12) sum -= values[first++];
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

// One planar channel as its x and y components.
struct Planar {
  std::vector<double> x, y;
  bool ok() const { return !x.empty(); }
};

Planar Split(const std::vector<Eigen::Vector2d>& channel) {
  Planar p;
  for (const auto& v : channel) {
    p.x.push_back(v.x());
    p.y.push_back(v.y());
  }
  return p;
}

// The margin of each row's averaged ZMP; NaN for a row without support (no foot carries 5 %).
std::vector<double> SupportMargins(const MetricSeries& series, const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> margins(series.t.size(), NAN);
  for (std::size_t r = 0; r < series.t.size(); ++r) {
    if (!series.support[r].empty()) margins[r] = SignedDistanceToPolygon(series.support[r], Eigen::Vector2d(x[r], y[r]));
  }
  return margins;
}

// A footstep counts once its foot carries weight at the time the plan has loaded it, and the
// ones after a step that fails do not. The place is measured against the plan from where each
// foot started, so that the plan's and the plant's standing differ by nothing that counts.
std::vector<WalkingRecord::Step> Footsteps(const MetricSeries& series, const WalkingPlanInfo& walk) {
  std::vector<WalkingRecord::Step> steps;
  const std::vector<double>& t = series.t;
  bool failed = false;
  for (const PlannedFootstep& planned : walk.footsteps) {
    WalkingRecord::Step step;
    step.foot = planned.foot;
    step.loaded = planned.loaded;
    const auto f = static_cast<std::size_t>(planned.foot);
    Eigen::Vector2d start_offset = Eigen::Vector2d::Zero();
    if (!series.foot_centre.empty() && f < series.foot_centre.front().size() && f < walk.initial_sole_centre.size()) {
      start_offset = series.foot_centre.front()[f] - walk.initial_sole_centre[f];
    }
    step.planned = planned.position + start_offset;
    const auto row = std::lower_bound(t.begin(), t.end(), planned.loaded) - t.begin();
    if (!failed && row < static_cast<std::ptrdiff_t>(t.size()) && f < series.foot_centre[row].size() &&
        f < walk.initial_sole_centre.size() && series.foot_carrying[row][f]) {
      step.completed = true;
      step.landed = series.foot_centre[row][f];
    } else {
      failed = true;
    }
    steps.push_back(step);
  }
  return steps;
}

}  // namespace

WalkingRecord CalcWalkingRecord(const MetricSeries& series, const WalkingPlanInfo& walk) {
  WalkingRecord record;
  const std::vector<double>& t = series.t;
  if (t.empty() || series.support.size() != t.size()) return record;
  const Planar zmp = Split(series.zmp);
  const std::vector<double> x = MovingAverage(t, zmp.x, 0.02), y = MovingAverage(t, zmp.y, 0.02);
  const std::vector<double> margins = SupportMargins(series, x, y);
  for (std::size_t r = 0; r < t.size(); ++r) {
    WalkingRecord::Row row;
    row.t = t[r];
    row.zmp = Eigen::Vector2d(x[r], y[r]);
    row.margin = margins[r];
    if (r < series.com.size()) row.com = series.com[r];
    row.com_reference = r < series.com_reference.size() ? series.com_reference[r] : Eigen::Vector2d::Constant(NAN);
    record.rows.push_back(row);
  }
  if (series.foot_centre.size() == t.size()) record.steps = Footsteps(series, walk);
  return record;
}

nlohmann::json ComputeMetrics(const MetricSeries& series, const PlantStatus& status, const PlantInfo& plant,
                              double duration, const WalkingPlanInfo* walk) {
  nlohmann::json metrics;
  metrics["outcome"] = ToString(status.outcome);
  metrics["outcome_time_s"] = status.t;
  if (!status.message.empty()) metrics["outcome_message"] = status.message;
  metrics["logged_rows"] = series.size();
  if (series.size() == 0) return metrics;

  const std::vector<double>& t = series.t;
  const ScheduleWindows w = CalcScheduleWindows(plant.payload_events, duration);
  auto reference = [&](const Planar& c) {
    if (w.reference_end <= 0) return Eigen::Vector2d(c.x[0], c.y[0]);
    return Eigen::Vector2d(MeanOver(t, c.x, w.reference_start, w.reference_end),
                           MeanOver(t, c.y, w.reference_start, w.reference_end));
  };
  const double count_from = std::min(1.0, duration);

  auto deviations = [&](const std::vector<double>& xs, const std::vector<double>& ys,
                        const Eigen::Vector2d& ref, const std::string& name) {
    double all = 0.0, steady = 0.0;
    for (std::size_t r = 0; r < t.size(); ++r) {
      const double time = t[r];
      if (time < count_from) continue;
      const double d = std::hypot(xs[r] - ref.x(), ys[r] - ref.y());
      all = std::max(all, d);
      if (!InTransient(w, time)) steady = std::max(steady, d);
    }
    metrics[name + "_deviation_max_m"] = all;
    if (!plant.payload_events.empty()) metrics[name + "_deviation_steady_max_m"] = steady;
  };

  // The ground truth channels a plant does not report (a plant without a base or a payload hand)
  // stay empty, and so do the metrics that need them.
  const Planar com = Split(series.com), zmp = Split(series.zmp), pelvis = Split(series.base),
               basket = Split(series.basket);
  if (com.ok()) deviations(com.x, com.y, reference(com), "com");
  if (zmp.ok()) {
    deviations(MovingAverage(t, zmp.x, 0.02), MovingAverage(t, zmp.y, 0.02), reference(zmp), "zmp");
    const Eigen::Vector2d ref = reference(zmp);
    const Eigen::Vector2d last(MeanOver(t, zmp.x, duration - 2.0, duration),
                               MeanOver(t, zmp.y, duration - 2.0, duration));
    if (!plant.payload_events.empty()) metrics["zmp_return_error_m"] = (last - ref).norm();
    if (series.support.size() == t.size()) {
      const std::vector<double> x = MovingAverage(t, zmp.x, 0.02), y = MovingAverage(t, zmp.y, 0.02);
      const std::vector<double> margins = SupportMargins(series, x, y);
      // A row with no support (no foot carries 5 %: in flight, or fallen onto something else)
      // has no margin to measure: its time is counted apart, so that one such row neither hides
      // the margin of the others nor passes unseen.
      double margin = std::numeric_limits<double>::infinity(), unsupported = 0.0;
      for (std::size_t r = 0; r < t.size(); ++r) {
        if (t[r] < count_from) continue;
        if (std::isnan(margins[r])) {
          unsupported += r > 0 ? t[r] - t[r - 1] : 0.0;
        } else {
          margin = std::min(margin, margins[r]);
        }
      }
      if (std::isfinite(margin)) metrics["zmp_margin_min_m"] = margin;
      metrics["zmp_unsupported_s"] = unsupported;
    }
  }

  if (walk != nullptr && !walk->footsteps.empty() && series.foot_centre.size() == t.size()) {
    int completed = 0;
    double error = 0.0;
    for (const WalkingRecord::Step& step : Footsteps(series, *walk)) {
      if (!step.completed) break;
      error = std::max(error, (step.landed - step.planned).norm());
      ++completed;
    }
    metrics["steps_completed"] = completed;
    if (completed > 0) metrics["footstep_error_max_m"] = error;
  }
  if (com.ok() && series.com_reference.size() == t.size()) {
    double tracking = -1.0;
    for (std::size_t r = 0; r < t.size(); ++r) {
      if (t[r] >= count_from && series.com_reference[r].allFinite()) {
        tracking = std::max(tracking, (series.com[r] - series.com_reference[r]).norm());
      }
    }
    if (tracking >= 0.0) metrics["com_tracking_error_max_m"] = tracking;
  }

  if (com.ok() && basket.ok() && w.has_plateau) {
    Eigen::Vector2d u(basket.x[0] - com.x[0], basket.y[0] - com.y[0]);
    if (u.norm() > 1e-9) {
      u.normalize();
      metrics["load_direction"] = {u.x(), u.y()};
      auto shift = [&](const Planar& c, const std::string& name) {
        if (!c.ok()) return;
        const Eigen::Vector2d plateau(MeanOver(t, c.x, w.plateau_start, w.plateau_end),
                                      MeanOver(t, c.y, w.plateau_start, w.plateau_end));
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
