#include "core/experiment/estimator_log.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/experiment/result_folder.h"
#include "core/sensing/sensor_screen.h"

namespace counterpoise {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream s(line);
  while (std::getline(s, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    cells.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool IsNanText(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text == "nan" || text == "-nan" || text == "+nan";
}

// A number, or nan for a nan cell; false for anything else.
bool ParseCell(const std::string& text, double* value) {
  if (IsNanText(text)) {
    *value = std::nan("");
    return true;
  }
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

std::map<std::string, int> IndexHeader(const std::vector<std::string>& header) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < header.size(); ++i) index.emplace(header[i], static_cast<int>(i));
  return index;
}

// An ifstream opens a folder without complaint and then reads nothing: say what is wrong instead.
std::ifstream OpenCsv(const std::string& path, const char* what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    throw InputError(path + ": no such file (expected " + what + " as CSV)");
  }
  if (status.type() == std::filesystem::file_type::directory) {
    throw InputError(path + ": expected " + std::string(what) + " as a CSV file, found a folder");
  }
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot be read" + (ec ? ": " + ec.message() : std::string(" (permission denied?)")));
  }
  return in;
}

std::string Where(const std::string& path, long row, const std::string& column, int column_index) {
  return path + ":" + std::to_string(row) + ": column " + std::to_string(column_index + 1) + " (" + column + ")";
}

}  // namespace

const std::vector<std::string>& WristLogStaticColumns() {
  static const std::vector<std::string> columns = {"t", "fx", "fy", "fz", "tx", "ty", "tz", "gx", "gy", "gz"};
  return columns;
}

const std::vector<std::string>& WristLogMotionColumns() {
  static const std::vector<std::string> columns = {"ax", "ay", "az", "wx", "wy", "wz", "dwx", "dwy", "dwz"};
  return columns;
}

WristLog ReadWristLog(const std::string& path, bool need_motion) {
  std::ifstream in = OpenCsv(path, "a wrist log");
  return ParseWristLog(in, path, need_motion);
}

WristLog ParseWristLog(std::istream& in, const std::string& path, bool need_motion) {
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ":1: empty file, expected a header row");
  const std::vector<std::string> header = SplitCsv(line);
  const std::map<std::string, int> index = IndexHeader(header);

  std::vector<int> static_cols, motion_cols;
  for (const auto& name : WristLogStaticColumns()) {
    const auto it = index.find(name);
    if (it == index.end()) {
      throw InputError(path + ":1: missing column '" + name + "' (every estimator needs t, fx, fy, fz, tx, ty, "
                       "tz, gx, gy, gz)");
    }
    static_cols.push_back(it->second);
  }
  WristLog log;
  log.has_motion_columns = true;
  for (const auto& name : WristLogMotionColumns()) {
    const auto it = index.find(name);
    if (it == index.end()) {
      if (need_motion) {
        throw InputError(path + ":1: missing column '" + name + "', which this estimator needs (it uses the "
                         "wrist's motion: ax, ay, az, wx, wy, wz, dwx, dwy, dwz)");
      }
      log.has_motion_columns = false;
      motion_cols.clear();
      break;
    }
    motion_cols.push_back(it->second);
  }

  double last_t = -std::numeric_limits<double>::infinity();
  long last_row = 0;
  std::vector<double> values(header.size());
  for (long row = 2; std::getline(in, line); ++row) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != header.size()) {
      throw InputError(path + ":" + std::to_string(row) + ": expected " + std::to_string(header.size()) +
                       " cells as in the header, found " + std::to_string(cells.size()));
    }
    auto parse = [&](int c) {
      if (!ParseCell(cells[c], &values[c])) {
        throw InputError(Where(path, row, header[c], c) + ": expected a number or nan, found '" + cells[c] + "'");
      }
      return values[c];
    };
    bool dropout = false;
    for (int c : static_cols) dropout |= std::isnan(parse(c));
    bool motion_ok = !motion_cols.empty();
    for (int c : motion_cols) motion_ok &= !std::isnan(parse(c));
    if (need_motion && !motion_ok) dropout = true;
    const double t = values[static_cols[0]];
    if (!std::isnan(t)) {
      if (t <= last_t) {
        std::ostringstream m;
        m.precision(17);
        m << Where(path, row, "t", static_cols[0]) << ": expected time to increase, found " << t << " after " << last_t
          << " (row " << last_row << ")";
        throw InputError(m.str());
      }
      last_t = t;
      last_row = row;
    }
    if (dropout) {
      ++log.dropouts;
      continue;
    }
    WristSample s;
    s.t = t;
    for (int k = 0; k < 3; ++k) {
      s.wrench.force[k] = values[static_cols[1 + k]];
      s.wrench.torque[k] = values[static_cols[4 + k]];
      s.gravity[k] = values[static_cols[7 + k]];
    }
    if (motion_ok) {
      for (int k = 0; k < 3; ++k) {
        s.accel[k] = values[motion_cols[k]];
        s.omega[k] = values[motion_cols[3 + k]];
        s.alpha[k] = values[motion_cols[6 + k]];
      }
      s.has_motion = true;
    }
    log.samples.push_back(s);
    log.rows.push_back(row);
  }
  return log;
}

void WriteEstimates(const std::string& path, const std::vector<TimedEstimate>& estimates) {
  std::ostringstream out;
  out << "t,mass,com_x,com_y,com_z,valid\n";
  for (const auto& e : estimates) {
    out << detail::FormatDouble(e.t) << ',' << detail::FormatDouble(e.estimate.mass);
    for (int i = 0; i < 3; ++i) out << ',' << detail::FormatDouble(e.estimate.com[i]);
    out << ',' << (e.estimate.valid ? 1 : 0) << '\n';
  }
  try {
    WriteFileAtomically(path, out.str());
  } catch (const RunError& e) {
    throw InputError(e.what());  // the --out the user named cannot be written
  }
}

GroundTruth PayloadTruth::At(double time) const {
  GroundTruth truth;
  if (t.empty()) return truth;
  auto it = std::upper_bound(t.begin(), t.end(), time + 1e-9);
  const std::size_t i = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin() - 1);
  truth.payload_mass = mass[i];
  truth.payload_com = com[i];
  return truth;
}

PayloadTruth ReadPayloadTruth(const std::string& trace_csv) {
  std::ifstream in = OpenCsv(trace_csv, "a trace.csv");
  return ParsePayloadTruth(in, trace_csv);
}

PayloadTruth ParsePayloadTruth(std::istream& in, const std::string& trace_csv) {
  std::string line;
  if (!std::getline(in, line)) throw InputError(trace_csv + ":1: empty file, expected a header row");
  const std::vector<std::string> header = SplitCsv(line);
  const std::map<std::string, int> index = IndexHeader(header);
  std::vector<int> cols;
  for (const char* name : {"t", "true_payload_mass", "true_payload_com_x", "true_payload_com_y", "true_payload_com_z"}) {
    const auto it = index.find(name);
    if (it == index.end()) throw InputError(trace_csv + ":1: missing column '" + std::string(name) + "'");
    cols.push_back(it->second);
  }
  PayloadTruth truth;
  for (long row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = SplitCsv(line);
    double v[5];
    for (int k = 0; k < 5; ++k) {
      if (cols[k] >= static_cast<int>(cells.size()) || !ParseCell(cells[cols[k]], &v[k])) {
        throw InputError(Where(trace_csv, row, header[cols[k]], cols[k]) + ": expected a number");
      }
    }
    // At() looks times up by bisection, which needs them strictly increasing.
    if (!(v[0] > (truth.t.empty() ? -std::numeric_limits<double>::infinity() : truth.t.back()))) {
      std::ostringstream m;
      m.precision(17);
      m << Where(trace_csv, row, "t", cols[0]) << ": expected time to increase, found " << v[0];
      if (!truth.t.empty()) m << " after " << truth.t.back();
      throw InputError(m.str());
    }
    truth.t.push_back(v[0]);
    truth.mass.push_back(v[1]);
    truth.com.emplace_back(v[2], v[3], v[4]);
  }
  return truth;
}

ReplayResult ReplayWristLog(const PayloadEstimator& estimator, const std::vector<WristSample>& samples,
                            const PayloadTruth* truth, double from) {
  ReplayResult result;
  std::unique_ptr<ComponentState> state = estimator.AllocateState();
  const bool oracle = estimator.needs_ground_truth();
  SensorScreen screen;  // as in a live run: a repeated sample does not reach the estimator
  PayloadEstimate e;
  double total_us = 0.0;
  long count = 0;
  for (const WristSample& s : samples) {
    if (s.t < from) continue;
    GroundTruth gt;
    const GroundTruth* gt_ptr = nullptr;
    if (oracle && truth != nullptr) {
      gt = truth->At(s.t);
      gt_ptr = &gt;
    }
    const auto start = std::chrono::steady_clock::now();
    screen.UpdateEstimate(estimator, EstimatorInput{s, gt_ptr}, *state, &e);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    total_us += us;
    result.max_update_us = std::max(result.max_update_us, us);
    ++count;
    result.estimates.push_back({s.t, e});
  }
  result.mean_update_us = count > 0 ? total_us / static_cast<double>(count) : 0.0;
  return result;
}

}  // namespace counterpoise
