// The experiment metrics, defined once and used by every experiment (docs/metrics.md).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/framework/balance_controller.h"
#include "core/framework/plant.h"
#include "core/framework/types.h"

namespace counterpoise {

/// What the metrics read of a run, one sample per logged row: the measured ZMP, and ground truth
/// by its type (GroundTruth), never by a plant's trace column names.
struct MetricSeries {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> zmp;     ///< measured ZMP [m]
  std::vector<Eigen::Vector2d> com;     ///< true whole-body CoM, ground projection [m]
  std::vector<Eigen::Vector2d> base;    ///< true base (pelvis) position, ground projection [m]
  std::vector<Eigen::Vector2d> basket;  ///< the first payload hand's basket; empty without a hand [m]
  /// The support polygon: the convex hull of the sole points of the feet carrying more than 5 % of
  /// the floor's total normal force; empty for a plant without soles [m].
  std::vector<std::vector<Eigen::Vector2d>> support;
  /// Each foot's sole centre (the mean of its sole points) and whether it carries more than 5 % of
  /// the floor's total normal force; empty for a plant without soles [m].
  std::vector<std::vector<Eigen::Vector2d>> foot_centre;
  std::vector<std::vector<bool>> foot_carrying;
  /// The CoM the controller makes the robot follow, NaN where it follows none [m].
  std::vector<Eigen::Vector2d> com_reference;

  /// One row; `com_reference` null when the controller follows no CoM reference.
  void Append(double t, const Zmp& measured, const GroundTruth& truth, const Eigen::Vector2d* com_reference = nullptr);
  std::size_t size() const { return t.size(); }
};

/// Mean of `values` over the samples with t0 <= t <= t1; NaN when there are none.
double MeanOver(const std::vector<double>& t, const std::vector<double>& values, double t0, double t1);

/// `values` smoothed by a trailing moving average over `window` seconds.
std::vector<double> MovingAverage(const std::vector<double>& t, const std::vector<double>& values, double window);

/// A walk as the metrics see it, row by row and footstep by footstep: what `walking.csv` and
/// `footsteps.csv` of a walking run hold, and what its plots draw.
struct WalkingRecord {
  struct Row {
    double t = 0.0;
    Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< measured, after the 20 ms moving average [m]
    double margin = 0.0;  ///< signed distance to the support polygon's edge; NaN without support [m]
    Eigen::Vector2d com = Eigen::Vector2d::Zero();            ///< true CoM, ground projection [m]
    Eigen::Vector2d com_reference = Eigen::Vector2d::Zero();  ///< NaN where the controller follows none [m]
  };
  struct Step {
    int foot = 0;
    Eigen::Vector2d planned = Eigen::Vector2d::Zero();  ///< where the plan puts it, from where the foot started [m]
    double loaded = 0.0;                                ///< when the plan has loaded it [s]
    bool completed = false;                             ///< its foot carries weight then, and every step before did
    Eigen::Vector2d landed = Eigen::Vector2d::Constant(NAN);  ///< the sole centre then; NaN unless completed [m]
  };
  std::vector<Row> rows;
  std::vector<Step> steps;
};

/// The record of a walk (no steps for a controller that reports no plan).
WalkingRecord CalcWalkingRecord(const MetricSeries& series, const WalkingPlanInfo& walk);

/// Time windows of the payload schedule that the metrics use.
struct ScheduleWindows {
  double reference_start = 1.0, reference_end = 2.5;  ///< quiet standing before the first load
  double plateau_start = 0, plateau_end = 0;          ///< last 2 s of the full-load hold
  bool has_plateau = false;
  /// [start, end) intervals excluded from the steady-state maxima: each event plus 1 s.
  std::vector<std::pair<double, double>> transients;
};
ScheduleWindows CalcScheduleWindows(const std::vector<PayloadEventInfo>& events, double duration);

/// The metrics of a run: its outcome, and every metric whose channels the plant reports:
///  - reference: each quantity's mean over 1.0–2.5 s;
///  - load direction: the horizontal unit vector from the true CoM's to the basket's ground
///    projection at t = 0;
///  - com/zmp/pelvis_shift_toward_load_plateau_m: signed displacement along it from the
///    reference, averaged over the last 2 s of the full-load hold (true CoM, measured ZMP, pelvis);
///  - com/zmp_deviation_max_m: largest horizontal distance from the reference from t = 1 s on
///    (the ZMP after a 20 ms moving average); *_steady_max_m: the same, counting only from 1 s
///    after each load or unload ends;
///  - zmp_return_error_m: distance of the ZMP's mean over the last 2 s from the reference;
///  - zmp_margin_min_m: the smallest distance of the ZMP (after the 20 ms moving average) to the
///    edge of the support polygon from t = 1 s on, negative outside;
///  - with a walking plan (`walk` not null, with footsteps): steps_completed, the footsteps taken
///    in order whose foot carries weight when the plan has loaded it; footstep_error_max_m, the
///    largest distance of such a foot's sole centre from its planned place then, each foot's
///    start offset from the plan taken out; and com_tracking_error_max_m, the largest distance of
///    the true CoM from the controller's CoM reference from t = 1 s on.
nlohmann::json ComputeMetrics(const MetricSeries& series, const PlantStatus& status, const PlantInfo& plant,
                              double duration, const WalkingPlanInfo* walk = nullptr);

}  // namespace counterpoise
