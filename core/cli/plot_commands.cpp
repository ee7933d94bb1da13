// `counterpoise plot RUN_DIR`: the figures of one result folder, drawn by scripts/plot_run.py
// (matplotlib, run by Debian's own Python interpreter). This file checks the folder, gathers what
// the script needs from config.resolved.yaml and manifest.json, runs the script and reports.
// `counterpoise plot --sweep DIR` does the same for a sweep folder's summary.csv with
// scripts/plot_sweep.py.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "core/cli/commands.h"
#include "core/framework/errors.h"
#include "core/framework/install_layout.h"

extern char** environ;

namespace counterpoise::cli {
namespace {

namespace fs = std::filesystem;

// Debian's interpreter, which sees Debian's python3-matplotlib (another `python3` may come first
// on PATH).
constexpr const char* kPython = "/usr/bin/python3";
constexpr const char* kRunScript = "plot_run.py";
constexpr const char* kSweepScript = "plot_sweep.py";
constexpr const char* kExpectedFolder =
    "expected a result folder of `counterpoise run` (manifest.json, config.resolved.yaml, trace.csv, "
    "metrics.json)";
constexpr const char* kExpectedSweepFolder =
    "expected a sweep folder of `counterpoise sweep` (sweep.json, summary.csv, runs/)";

// The script `name`: in COUNTERPOISE_SCRIPTS_DIR when set, else in the installed (or built)
// tree's <datadir>/counterpoise/scripts (core/framework/install_layout.h).
fs::path Script(const char* name) {
  if (const char* env = std::getenv("COUNTERPOISE_SCRIPTS_DIR"); env != nullptr && *env != '\0') {
    const fs::path dir(env);
    if (!fs::is_regular_file(dir / name)) {
      throw InputError("COUNTERPOISE_SCRIPTS_DIR=" + dir.string() + ": expected a folder holding " + name +
                       ", found none");
    }
    return dir / name;
  }
  const fs::path dir = DataDir() / "scripts";
  if (!fs::is_regular_file(dir / name)) {
    throw RunError((dir / name).string() +
                   ": not found; the plot scripts are installed beside the models (set "
                   "COUNTERPOISE_SCRIPTS_DIR to the folder that holds them)");
  }
  return dir / name;
}

// What is at `path`; not_found when nothing is. An unreadable folder on the way is bad input with
// its reason, not the std::filesystem exception the throwing overloads would raise.
fs::file_type TypeOf(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && status.type() != fs::file_type::not_found) {
    throw InputError(path.string() + ": cannot be read: " + ec.message());
  }
  return status.type();
}

void CheckTrace(const fs::path& run_dir) {
  const fs::path trace = run_dir / "trace.csv";
  const fs::file_type type = TypeOf(trace);
  if (type == fs::file_type::not_found) {
    throw InputError(run_dir.string() + ": no trace.csv; " + kExpectedFolder);
  }
  if (type != fs::file_type::regular) throw InputError(trace.string() + ": not a regular file");
  std::ifstream in(trace);
  std::string header;
  if (!in || !std::getline(in, header)) {
    throw InputError(trace.string() + ": cannot be read, or empty; expected a CSV header starting with 't'");
  }
  if (header.rfind("t,", 0) != 0 && header != "t") {
    throw InputError(trace.string() + ": expected a CSV header starting with 't', found '" +
                     header.substr(0, 40) + "'");
  }
  std::string first_row;
  if (!std::getline(in, first_row) || first_row.empty()) {
    throw InputError(trace.string() + ": a header but no rows; expected at least one logged row");
  }
}

nlohmann::json ReadManifest(const fs::path& run_dir) {
  const fs::path path = run_dir / "manifest.json";
  if (TypeOf(path) != fs::file_type::regular) {
    throw InputError(run_dir.string() + ": no manifest.json; " + kExpectedFolder);
  }
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot be read");
  nlohmann::json manifest;
  try {
    in >> manifest;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON (" + e.what() + ")");
  }
  const auto status = manifest.find("status");
  if (!manifest.is_object() || status == manifest.end() || !status->is_string()) {
    throw InputError(path.string() + ": expected an object with a \"status\" string");
  }
  if (*status != "complete") {
    std::string message = path.string() + ": status is \"" + status->get<std::string>() +
                          "\", expected \"complete\" (the run was interrupted, failed or is still running)";
    if (const auto error = manifest.find("error"); error != manifest.end() && error->is_string()) {
      message += ": " + error->get<std::string>();
    }
    throw InputError(message);
  }
  return manifest;
}

template <class T>
T Scalar(const YAML::Node& node, const std::string& where, const char* expected) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(where + ": expected " + expected);
  }
}

// What the plot script needs from the resolved config: title parts and the payload schedule.
void AddConfig(const fs::path& run_dir, nlohmann::json* spec) {
  const fs::path path = run_dir / "config.resolved.yaml";
  if (TypeOf(path) == fs::file_type::not_found) return;  // the plots then have no events marked
  YAML::Node loaded;
  try {
    loaded = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw InputError(path.string() + ": not valid YAML (" + e.what() + ")");
  }
  const YAML::Node config = loaded;  // const: looking a key up never adds it
  if (!config.IsMap()) throw InputError(path.string() + ": expected a map at the top level");
  const std::string file = path.string() + ": ";
  if (config["description"]) {
    (*spec)["subtitle"] = Scalar<std::string>(config["description"], file + "description", "a string");
  }
  if (config["duration"]) (*spec)["duration"] = Scalar<double>(config["duration"], file + "duration", "a number");
  for (const char* section : {"estimator", "controller"}) {
    if (config[section] && config[section]["type"]) {
      (*spec)[section] = Scalar<std::string>(config[section]["type"], file + section + ".type", "a string");
    }
  }

  nlohmann::json events = nlohmann::json::array();
  const YAML::Node plant = config["plant"];
  if (plant && plant.IsMap() && plant["type"]) {
    const std::string type = Scalar<std::string>(plant["type"], file + "plant.type", "a string");
    const YAML::Node payloads = plant[type] ? plant[type]["payloads"] : YAML::Node();
    if (payloads) {
      const std::string key = "plant." + type + ".payloads";
      if (!payloads.IsSequence()) throw InputError(file + key + ": expected a list");
      for (std::size_t i = 0; i < payloads.size(); ++i) {
        const YAML::Node p = payloads[i];
        const std::string at = file + key + "[" + std::to_string(i) + "]";
        if (!p.IsMap()) throw InputError(at + ": expected a map");
        nlohmann::json event;
        event["time"] = Scalar<double>(p["time"], at + ".time", "a number");
        event["duration"] = p["duration"] ? Scalar<double>(p["duration"], at + ".duration", "a number") : 0.0;
        event["action"] = Scalar<std::string>(p["action"], at + ".action", "load or unload");
        event["mass"] = p["mass"] ? Scalar<double>(p["mass"], at + ".mass", "a number") : 0.0;
        if (p["name"]) event["name"] = Scalar<std::string>(p["name"], at + ".name", "a string");
        events.push_back(std::move(event));
      }
    }
  }
  (*spec)["events"] = std::move(events);
}

std::string Title(const fs::path& run_dir, const nlohmann::json& manifest, const nlohmann::json& spec) {
  std::string title = (run_dir.filename().empty() ? run_dir.parent_path() : run_dir).filename().string();
  if (const auto file = manifest.find("config_file"); file != manifest.end() && file->is_string()) {
    title = fs::path(file->get<std::string>()).stem().string();
  }
  std::string parts;
  for (const char* section : {"controller", "estimator"}) {
    if (spec.contains(section)) parts += std::string(parts.empty() ? "" : ", ") + section + " " + spec[section].get<std::string>();
  }
  return parts.empty() ? title : title + " (" + parts + ")";
}

struct ChildResult {
  int status = 0;
  std::string out, err;
};

// Runs argv[0] (an absolute path) with the given arguments, collecting stdout and stderr.
ChildResult RunChild(const std::vector<std::string>& args) {
  std::array<int, 2> out{-1, -1}, err{-1, -1};
  if (pipe2(out.data(), O_CLOEXEC) != 0 || pipe2(err.data(), O_CLOEXEC) != 0) {
    throw RunError(std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  close(err[1]);
  if (spawned != 0) {
    close(out[0]);
    close(err[0]);
    throw RunError(std::string(argv[0]) + ": cannot run (" + std::strerror(spawned) +
                   "); the plots need Debian's python3 and python3-matplotlib: run scripts/install-deps");
  }
  ChildResult result;
  std::array<pollfd, 2> fds{pollfd{out[0], POLLIN, 0}, pollfd{err[0], POLLIN, 0}};
  std::array<std::string*, 2> sinks{&result.out, &result.err};
  int open_fds = 2;
  char buffer[4096];
  while (open_fds > 0) {
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = read(fds[i].fd, buffer, sizeof(buffer));
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  while (waitpid(pid, &result.status, 0) < 0 && errno == EINTR) {
  }
  return result;
}

// Runs scripts/`name` with Debian's interpreter on `folder`, then passes on what it printed: the
// paths written on stdout. The script's exit code 2 means that it found the folder's files
// unplottable, which is bad input; any other failure is the script's.
int RunPlotScript(const char* name, const std::vector<std::string>& options, const fs::path& folder) {
  const fs::path script = Script(name);
  // -E: PYTHON* variables meant for another interpreter must not reach this one.
  std::vector<std::string> args = {kPython, "-E", script.string()};
  args.insert(args.end(), options.begin(), options.end());
  args.insert(args.end(), {"--", folder.string()});
  const ChildResult child = RunChild(args);
  std::string err = child.err;
  while (!err.empty() && err.back() == '\n') err.pop_back();
  if (WIFEXITED(child.status) && WEXITSTATUS(child.status) == kExitBadInput) {
    throw InputError(err.empty() ? folder.string() + ": the plot script " + name + " refused its files" : err);
  }
  if (!WIFEXITED(child.status) || WEXITSTATUS(child.status) != 0) {
    std::string how = WIFEXITED(child.status) ? "exit code " + std::to_string(WEXITSTATUS(child.status))
                                              : "killed by signal " + std::to_string(WTERMSIG(child.status));
    throw RunError("plot: " + script.string() + " failed (" + how + ")" + (err.empty() ? "" : ":\n" + err));
  }
  std::cerr << child.err;
  std::cout << child.out;
  return 0;
}

int PlotRun(const fs::path& run_dir, double dpi) {
  const fs::file_type type = TypeOf(run_dir);
  if (type == fs::file_type::not_found) throw InputError(run_dir.string() + ": no such folder; " + kExpectedFolder);
  if (type != fs::file_type::directory) throw InputError(run_dir.string() + ": not a folder; " + kExpectedFolder);
  CheckTrace(run_dir);
  const nlohmann::json manifest = ReadManifest(run_dir);
  nlohmann::json spec = nlohmann::json::object();
  try {
    AddConfig(run_dir, &spec);
  } catch (const YAML::Exception& e) {
    // yaml-cpp throws when a key is looked up below a scalar, e.g. `plant: 3`.
    throw InputError((run_dir / "config.resolved.yaml").string() +
                     ": expected the resolved config that `counterpoise run` writes, found another structure (" +
                     e.what() + ")");
  }
  spec["title"] = Title(run_dir, manifest, spec);

  std::ostringstream dpi_text;
  dpi_text << dpi;
  return RunPlotScript(kRunScript, {"--spec", spec.dump(), "--dpi", dpi_text.str()}, run_dir);
}

// summary.csv as `counterpoise sweep` writes it: a header from run_id to status, and a row per run.
void CheckSummary(const fs::path& dir) {
  const fs::path summary = dir / "summary.csv";
  const fs::file_type type = TypeOf(summary);
  if (type == fs::file_type::not_found) {
    std::string message = dir.string() + ": no summary.csv; " + kExpectedSweepFolder;
    if (TypeOf(dir / "sweep.json") == fs::file_type::regular) {
      message += " (it has a sweep.json: `counterpoise sweep --merge " + dir.string() + "` rebuilds the summary)";
    }
    throw InputError(message);
  }
  if (type != fs::file_type::regular) throw InputError(summary.string() + ": not a regular file; " + kExpectedSweepFolder);
  std::ifstream in(summary);
  std::string header;
  if (!in || !std::getline(in, header) || header.empty()) {
    throw InputError(summary.string() + ": cannot be read, or empty; expected a header 'run_id,...,status,error,...' "
                     "and a row per run");
  }
  if (header.rfind("run_id,", 0) != 0 || header.find(",status,") == std::string::npos) {
    throw InputError(summary.string() + ": expected a header 'run_id,<swept columns>,status,error,<metrics>', found '" +
                     header.substr(0, 60) + (header.size() > 60 ? "...'" : "'"));
  }
  std::string row;
  while (std::getline(in, row) && row.empty()) {
  }
  if (row.empty()) {
    throw InputError(summary.string() + ": a header but no runs; expected at least one row (a sweep of no runs "
                     "has nothing to plot)");
  }
}

}  // namespace

int PlotSweep(const fs::path& dir, double dpi) {
  const fs::file_type type = TypeOf(dir);
  if (type == fs::file_type::not_found) throw InputError(dir.string() + ": no such folder; " + kExpectedSweepFolder);
  if (type != fs::file_type::directory) throw InputError(dir.string() + ": not a folder; " + kExpectedSweepFolder);
  CheckSummary(dir);
  std::ostringstream dpi_text;
  dpi_text << dpi;
  return RunPlotScript(kSweepScript, {"--dpi", dpi_text.str()}, dir);
}

void AddPlotCommands(CLI::App& app, std::vector<Command>* commands) {
  struct Options {
    std::string run_dir, sweep_dir;
    double dpi = kDefaultPlotDpi;
  };
  auto o = std::make_shared<Options>();
  CLI::App* plot = app.add_subcommand(
      "plot", "draw a result folder's figures (CoM, ZMP and pelvis along the load direction, payload "
              "mass), or with --sweep a sweep folder's summary figures, as PNG files inside it");
  CLI::Option* run = plot->add_option("run_dir", o->run_dir, "result folder written by `counterpoise run`");
  CLI::Option* sweep = plot->add_option(
      "--sweep", o->sweep_dir,
      "sweep folder written by `counterpoise sweep`: one figure per metric against the swept value "
      "(DIR/sweep_<metric>.png) and DIR/summary.md, drawn by scripts/plot_sweep.py");
  sweep->excludes(run);
  plot->add_option("--dpi", o->dpi, "resolution of the PNG files")->check(CLI::Range(20.0, 600.0));
  commands->push_back({plot, [o, sweep] {
                         if (sweep->count() > 0) return PlotSweep(o->sweep_dir, o->dpi);
                         if (o->run_dir.empty()) {
                           throw InputError("plot: expected a result folder (RUN_DIR) or --sweep DIR, found neither");
                         }
                         return PlotRun(o->run_dir, o->dpi);
                       }});
}

}  // namespace counterpoise::cli
