// Estimators on recorded logs: reading and checking a wrist log (the <sensor>.csv, e.g. wrist_right.csv, a run
// writes, or one recorded on a real robot), replaying it through any estimator, and writing the
// estimates.
//
// A wrist log may open with `# key: value` lines (the sensor, and the known tool beyond it: mass,
// CoM, inertia), then has a row of column names and the columns t, fx, fy, fz, tx, ty, tz, gx, gy,
// gz and, for estimators that use motion, ax, ay, az, wx, wy, wz, dwx, dwy, dwz (core/framework/types.h,
// WristSample, for units and frames). Column order is free and extra columns are ignored. A nan
// cell is a sensor dropout: its row is skipped and counted. docs/logs.md has the format.
#pragma once

#include <Eigen/Core>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "core/framework/payload_estimator.h"
#include "core/model/payload_math.h"
#include "core/framework/types.h"

namespace counterpoise {

/// The static columns every estimator needs, and the motion columns.
const std::vector<std::string>& WristLogStaticColumns();
const std::vector<std::string>& WristLogMotionColumns();

/// What the `# key: value` lines before the column names say.
struct WristLogHeader {
  std::string sensor;                    ///< `# sensor:`; empty when not given
  std::optional<RigidBodyInertia> tool;  ///< `# tool_mass:`, `# tool_com:`, `# tool_inertia:`
  long column_row = 1;                   ///< the file line of the column names
};

struct WristLog {
  WristLogHeader header;
  std::vector<WristSample> samples;  ///< rows without dropouts, in time order
  std::vector<long> rows;            ///< the file line (1: the first) of each sample
  long dropouts = 0;                 ///< rows skipped for a nan cell in a needed column
  bool has_motion_columns = false;
};

/// The `# key: value` lines a run writes before a wrist log's column names: the sensor and, when
/// `tool` is not null, its mass properties (shortest text that reads back to the same doubles).
std::string FormatWristLogHeader(const std::string& sensor, const RigidBodyInertia* tool);

/// Reads the `# key: value` lines at the start of a wrist log. Throws InputError naming the file,
/// the line and what was expected for: a line that is not `# key: value`, an unknown or repeated
/// key, a value that is not the numbers its key takes, a tool given in part.
WristLogHeader ParseWristLogHeader(std::istream& in, const std::string& path);
WristLogHeader ReadWristLogHeader(const std::string& path);

/// Reads a wrist log: its header lines as ParseWristLogHeader, then the columns. Throws InputError
/// naming the file, the line and the column for: a missing file, a missing column (the motion ones
/// only when `need_motion`), a row with another number of cells than the column names, a cell that
/// is neither a number nor nan, a time that does not increase. Without `need_motion`, a row's motion
/// is used when its motion cells are all numbers.
WristLog ReadWristLog(const std::string& path, bool need_motion);

/// The same from a stream (tests, fuzzing); `path` names it in messages.
WristLog ParseWristLog(std::istream& in, const std::string& path, bool need_motion);

/// One estimate at a sample time, as OUT.csv has it.
struct TimedEstimate {
  double t = 0.0;
  PayloadEstimate estimate;
};

/// Writes t, mass, com_x, com_y, com_z, valid. Throws InputError when the file cannot be written.
void WriteEstimates(const std::string& path, const std::vector<TimedEstimate>& estimates);

/// Ground truth along a log (trace.csv's true_payload_* columns), for oracles and scoring.
struct PayloadTruth {
  std::vector<double> t;
  std::vector<double> mass;
  std::vector<Eigen::Vector3d> com;
  /// The truth at the last time ≤ t (the first one before it).
  GroundTruth At(double t) const;
};

/// Reads t, true_payload_mass, true_payload_com_x/y/z from a trace.csv.
PayloadTruth ReadPayloadTruth(const std::string& trace_csv);

/// The same from a stream; `trace_csv` names it in messages.
PayloadTruth ParsePayloadTruth(std::istream& in, const std::string& trace_csv);

struct ReplayResult {
  std::vector<TimedEstimate> estimates;
  double mean_update_us = 0.0;  ///< wall time per Update call
  double max_update_us = 0.0;
};

/// Runs an estimator over samples with t ≥ `from`, a fresh state for the run. `truth` goes to an
/// estimator that needs ground truth (an oracle); it is null for a log without it, and the oracle
/// then reports invalid estimates.
ReplayResult ReplayWristLog(const PayloadEstimator& estimator, const std::vector<WristSample>& samples,
                            const PayloadTruth* truth, double from = -1e300);

}  // namespace counterpoise
