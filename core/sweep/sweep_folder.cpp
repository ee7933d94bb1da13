#include "core/sweep/sweep_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "core/experiment/result_folder.h"
#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/sweep/sweep_runner.h"

namespace counterpoise::detail {
namespace {

namespace fs = std::filesystem;

constexpr int kIndexFormat = 1;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<nlohmann::json> ReadJson(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    return nlohmann::json::parse(ReadText(path));
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::string IsoTime() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// --- sweep.json ----------------------------------------------------------------------------------

nlohmann::json IndexOf(const Sweep& sweep) {
  nlohmann::json index;
  index["format"] = kIndexFormat;
  index["sweep_file"] = sweep.file;
  index["base"] = sweep.base_file;
  index["overrides"] = sweep.overrides;
  index["columns"] = sweep.columns;
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : sweep.runs) runs.push_back({{"id", run.id}, {"values", run.labels}});
  index["runs"] = runs;
  return index;
}

nlohmann::json ReadIndex(const fs::path& dir) {
  const fs::path path = dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(dir.string() + ": no sweep.json; expected a sweep folder written by `counterpoise sweep`");
  }
  const auto index = ReadJson(path);
  if (!index || !index->is_object() || !index->contains("runs") || !(*index)["runs"].is_array() ||
      !index->contains("columns") || index->value("format", 0) != kIndexFormat) {
    throw InputError(path.string() + ": expected a sweep index (format " + std::to_string(kIndexFormat) +
                     ") with columns and runs, found something else");
  }
  return *index;
}

// The runs of a folder's sweep must be the runs of this sweep: two sweeps in one folder would mix
// --- summary.csv ---------------------------------------------------------------------------------

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string JsonCell(const nlohmann::json& value) {
  if (value.is_null()) return "";
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  if (value.is_number_unsigned()) return std::to_string(value.get<unsigned long long>());
  if (value.is_number_float()) {
    const double v = value.get<double>();
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
    return std::string(buffer, result.ptr);
  }
  return value.dump();
}

// Metrics as flat columns: {"a": {"b": 1}, "c": [2, 3]} gives a.b, c[0], c[1].
void Flatten(const nlohmann::json& value, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) Flatten(item, prefix.empty() ? key : prefix + "." + key, out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) Flatten(value[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    (*out)[prefix] = JsonCell(value);
  }
}

}  // namespace

void CreateSweepFolder(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(dir.string() + ": expected a sweep folder, found a file");
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec) && !fs::exists(dir / "sweep.json", ec)) {
    throw InputError(dir.string() + ": exists and is no sweep folder (no sweep.json); choose another --out");
  }
  fs::create_directories(dir / "runs", ec);
  if (!ec) fs::create_directories(dir / "logs", ec);
  if (ec) throw InputError(dir.string() + ": cannot be created: " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(dir.string() + ": the sweep folder is not writable");
}

void WriteIndex(const fs::path& dir, const Sweep& sweep) {
  const nlohmann::json index = IndexOf(sweep);
  const fs::path path = dir / "sweep.json";
  std::error_code ec;
  if (fs::exists(path, ec)) {
    const nlohmann::json existing = ReadIndex(dir);
    if (existing["columns"] != index["columns"] || existing["runs"] != index["runs"]) {
      throw InputError(dir.string() + ": holds another sweep (its sweep.json, from " +
                       existing.value("sweep_file", std::string("?")) +
                       ", lists other runs); choose another --out, or run the same sweep file with the "
                       "same --set arguments");
    }
    return;
  }
  WriteFileAtomically(path, index.dump(2) + "\n");
}

RunState ReadRunState(const fs::path& run_dir, const std::string& id) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return {"missing", ""};
  const auto manifest = ReadJson(run_dir / "manifest.json");
  if (!manifest || !manifest->is_object() || !(*manifest).contains("status") || !(*manifest)["status"].is_string()) {
    return {"running", ""};
  }
  RunState state{(*manifest)["status"].get<std::string>(), manifest->value("error", std::string())};
  if (state.status == "complete") {
    // A complete folder must hold the run it is named after.
    std::string actual;
    try {
      actual = RunIdOf(YAML::LoadFile((run_dir / "config.resolved.yaml").string()));
    } catch (const YAML::Exception&) {
    }
    if (actual != id) {
      return {"failed", "config.resolved.yaml does not belong to run " + id + (actual.empty() ? "" : " (it is run " + actual + ")")};
    }
    if (!fs::is_regular_file(run_dir / "metrics.json", ec)) return {"failed", "complete, but metrics.json is missing"};
  }
  return state;
}

namespace {

std::string SummaryText(const fs::path& dir, const nlohmann::json& index, SweepCounts* counts) {
  std::vector<std::string> columns;
  for (const auto& c : index["columns"]) columns.push_back(c.get<std::string>());
  struct Row {
    std::string id;
    std::vector<std::string> labels;
    RunState state;
    std::map<std::string, std::string> metrics;
  };
  std::vector<Row> rows;
  std::set<std::string> metric_names;
  *counts = SweepCounts{};
  for (const auto& run : index["runs"]) {
    Row row;
    row.id = run.at("id").get<std::string>();
    for (const auto& label : run.at("values")) row.labels.push_back(label.get<std::string>());
    const fs::path run_dir = dir / "runs" / row.id;
    row.state = ReadRunState(run_dir, row.id);
    if (row.state.status == "complete") {
      if (const auto metrics = ReadJson(run_dir / "metrics.json")) Flatten(*metrics, "", &row.metrics);
      for (const auto& [name, value] : row.metrics) metric_names.insert(name);
    }
    ++counts->total;
    if (row.state.status == "complete") ++counts->complete;
    else if (row.state.status == "failed") ++counts->failed;
    else if (row.state.status == "running") ++counts->running;
    else ++counts->missing;
    rows.push_back(std::move(row));
  }
  // The outcome first, then the metrics by name.
  std::vector<std::string> metrics;
  if (metric_names.erase("outcome")) metrics.push_back("outcome");
  metrics.insert(metrics.end(), metric_names.begin(), metric_names.end());

  std::ostringstream out;
  out << "run_id";
  for (const auto& c : columns) out << ',' << CsvCell(c);
  out << ",status,error";
  for (const auto& m : metrics) out << ',' << CsvCell(m);
  out << '\n';
  for (const auto& row : rows) {
    out << row.id;
    for (const auto& label : row.labels) out << ',' << CsvCell(label);
    out << ',' << row.state.status << ',' << CsvCell(row.state.error);
    for (const auto& m : metrics) {
      const auto it = row.metrics.find(m);
      out << ',' << (it == row.metrics.end() ? "" : CsvCell(it->second));
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace

void MarkFailed(const fs::path& run_dir, const std::string& id, const std::string& reason) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw RunError(run_dir.string() + ": cannot be created: " + ec.message());
  for (const auto& item : fs::directory_iterator(run_dir, ec)) {
    if (item.path().extension() == ".tmp") fs::remove(item.path(), ec);
  }
  nlohmann::json manifest = nlohmann::json::object();
  if (const auto existing = ReadJson(run_dir / "manifest.json"); existing && existing->is_object()) {
    manifest = *existing;
  }
  manifest["run_id"] = id;
  manifest["status"] = "failed";
  manifest["error"] = reason;
  manifest["end_time"] = IsoTime();
  WriteFileAtomically(run_dir / "manifest.json", manifest.dump(2) + "\n");
}

std::deque<std::size_t> SelectRuns(const fs::path& dir, const Sweep& sweep, const SweepOptions& options,
                                   const std::set<std::string>& only, std::size_t* selected, std::size_t* skipped) {
  std::deque<std::size_t> pending;
  std::vector<std::string> existing;
  for (const auto& run : sweep.runs) {
    if (!options.shard.Contains(run.index)) continue;
    if (!only.empty() && !only.count(run.id)) continue;
    ++*selected;
    const fs::path run_dir = dir / "runs" / run.id;
    const std::string status = RunFolderStatus(run_dir, run.id);
    if (status == "missing") {
      pending.push_back(run.index);
    } else if (!options.resume) {
      existing.push_back(run.id + " (" + status + ")");
    } else if (status == "complete") {
      ++*skipped;
    } else {
      pending.push_back(run.index);
    }
  }
  if (!existing.empty()) {
    throw InputError(dir.string() + ": " + std::to_string(existing.size()) + " of the runs to run already have a folder, e.g. runs/" +
                     existing.front() + "; pass --resume to keep the complete ones and rerun the rest, or choose another --out");
  }
  std::error_code ec;
  for (const std::size_t r : pending) {
    fs::remove_all(dir / "runs" / sweep.runs[r].id, ec);  // a run left "running" or "failed" starts afresh
    if (ec) throw RunError((dir / "runs" / sweep.runs[r].id).string() + ": cannot be removed: " + ec.message());
  }
  return pending;
}

std::string LastLine(const fs::path& log) {
  std::string text = ReadText(log);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.rfind('\n');
  std::string line = nl == std::string::npos ? text : text.substr(nl + 1);
  if (line.size() > 500) line = line.substr(0, 500) + "…";
  return line;
}

SliceLock::SliceLock(const fs::path& dir, const Shard& shard) {
  path_ = dir / (".lock-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count));
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path_.string() + ": cannot be created: " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string holder = ReadText(path_);
    ::close(fd_);
    throw InputError(dir.string() + ": another sweep is running slice " + std::to_string(shard.index) + "/" +
                     std::to_string(shard.count) + " into it" + (holder.empty() ? "" : " (" + holder + ")") +
                     "; wait for it to end, or choose another --out");
  }
  const std::string holder = "pid " + std::to_string(getpid()) + " on " + HostName();
  if (ftruncate(fd_, 0) == 0) {
    const ssize_t n = ::write(fd_, holder.data(), holder.size());
    (void)n;
  }
}

SliceLock::~SliceLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace counterpoise::detail

namespace counterpoise {

namespace fs = std::filesystem;

std::string RunFolderStatus(const fs::path& run_dir, const std::string& id) {
  return detail::ReadRunState(run_dir, id).status;
}

SweepCounts RebuildSummary(const fs::path& dir) {
  const nlohmann::json index = detail::ReadIndex(dir);
  SweepCounts counts;
  const std::string text = detail::SummaryText(dir, index, &counts);
  // Several shards may rebuild one folder's summary at once: WriteFileAtomically's temporary
  // names are unique per host and process, and the last rename wins with a whole file.
  WriteFileAtomically(dir / "summary.csv", text);
  return counts;
}

}  // namespace counterpoise
