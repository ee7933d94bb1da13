// `counterpoise view RUN [--out FILE.html]` and `view --sweep DIR`: a replay of a run in one
// self-contained HTML page. The robot is drawn from its URDF's primitives, and each link without
// one as the box of its inertia (neither built-in model has primitives), posed frame by frame from the trace's base pose and joint
// angles through the robot model; the page (viewer/) is three.js bundled at build time, and the
// data is embedded in it, so nothing is fetched when it is opened.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "core/cli/commands.h"
#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/framework/install_layout.h"
#include "core/model/kinematics.h"
#include "core/model/link_shapes.h"
#include "core/model/model_description.h"

namespace counterpoise::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Frames at most this often: the page stays a few MB for a long run and plays smoothly.
constexpr double kFrameRate = 50.0;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

json ReadManifest(const fs::path& run) {
  const fs::path file = run / "manifest.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw InputError(run.string() + ": expected a result folder of `counterpoise run` (one with manifest.json), found " +
                     (fs::is_directory(run, ec) ? "a folder without it" : fs::exists(run, ec) ? "a file" : "no such folder"));
  }
  json manifest = json::parse(ReadText(file), nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object()) throw InputError(file.string() + ": expected JSON, found text that is not");
  return manifest;
}

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
};

Table ReadTrace(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be read");
  Table table;
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) table.columns.push_back(cell);
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(cell.c_str(), &end));
      if (end == cell.c_str()) {
        throw InputError(file.string() + ":" + std::to_string(number) + ": expected a number, found '" + cell + "'");
      }
    }
    if (row.size() != table.columns.size()) {
      throw InputError(file.string() + ":" + std::to_string(number) + ": expected " + std::to_string(table.columns.size()) +
                       " cells, found " + std::to_string(row.size()));
    }
    table.rows.push_back(std::move(row));
  }
  if (table.rows.empty()) throw InputError(file.string() + ": expected rows below the column names, found none");
  return table;
}

double Round(double v) { return std::isfinite(v) ? std::round(v * 1e5) / 1e5 : v; }

// Convex hull of points in the plane (monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> Hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// What the page draws of one link: a primitive of its URDF (visual, else collision), or the box
// with the link's mass and principal moments (a uniform box of sides a, b, c has I_x =
// m(b² + c²)/12, ...) at its CoM along its principal axes.
struct Drawable {
  int link = -1;
  std::string kind;  // "box", "cylinder" (along its z), "sphere"
  std::string from;  // "visual or collision" or "inertia"
  Eigen::Vector3d size;
  Pose in_link;  // its frame in the link frame
};

std::vector<Drawable> Drawables(const RobotDescription& robot) {
  const auto shapes = ReadLinkShapes(robot.source);
  std::vector<Drawable> drawn;
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    bool primitive = false;
    if (const auto it = shapes.find(robot.links[i].name); it != shapes.end()) {
      for (const LinkShape& shape : it->second) {
        // Meshes are not drawn: a link of meshes only is drawn as its inertia.
        if (shape.kind == LinkShape::Kind::kMesh) continue;
        const char* kind = shape.kind == LinkShape::Kind::kBox ? "box" : shape.kind == LinkShape::Kind::kCylinder ? "cylinder" : "sphere";
        drawn.push_back({static_cast<int>(i), kind, "visual or collision", shape.size, shape.origin});
        primitive = true;
      }
    }
    const auto& inertial = robot.links[i].inertial;
    if (primitive || !inertial || inertial->mass <= 0.0) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertial->inertia);
    Eigen::Matrix3d axes = eigen.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) *= -1.0;
    const Eigen::Vector3d I = eigen.eigenvalues();
    Drawable box{static_cast<int>(i), "box", "inertia", {}, {}};
    for (int k = 0; k < 3; ++k) {
      const double squared = 6.0 * (I[(k + 1) % 3] + I[(k + 2) % 3] - I[k]) / inertial->mass;
      // A side a thin rod's inertia cannot give (rounding) still shows: 1 cm.
      box.size[k] = std::max(0.01, std::sqrt(std::max(0.0, squared)));
    }
    box.in_link.rotation = axes;
    box.in_link.translation = inertial->com;
    drawn.push_back(box);
  }
  return drawn;
}

// The replay data of one run (the page's JSON).
json RunReplay(const fs::path& run) {
  const json manifest = ReadManifest(run);
  const std::string status = manifest.value("status", "");
  if (status != "complete") {
    throw InputError((run / "manifest.json").string() + ": expected a complete run, found status '" + status + "'");
  }
  const YAML::Node config = LoadYamlFile((run / "config.resolved.yaml").string());
  const std::string plant = Lookup(Lookup(config, "plant"), "type").IsDefined() ? config["plant"]["type"].Scalar() : "";
  const YAML::Node model_node = Lookup(Lookup(Lookup(config, "plant"), plant), "model");
  if (!model_node.IsDefined() || !model_node.IsScalar()) {
    throw InputError((run / "config.resolved.yaml").string() + ": plant." + plant +
                     ": expected a plant with a robot model (simbody_humanoid's model), found plant '" + plant + "' without one");
  }
  const RobotModel model = LoadRobotModel(model_node.Scalar());
  const RobotDescription& robot = model.robot;
  const KinematicModel km(robot);
  KinematicData data(km);

  const fs::path trace_file = run / "trace.csv";
  const Table trace = ReadTrace(trace_file);
  std::vector<std::string> missing;
  auto need = [&](const std::string& name) {
    const int c = trace.Column(name);
    if (c < 0) missing.push_back(name);
    return c;
  };
  const int t_col = need("t");
  std::vector<int> base_col;
  for (const char* name : {"base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"}) base_col.push_back(need(name));
  std::vector<int> q_col;
  for (const auto& joint : robot.ActuatedNames()) q_col.push_back(need("q_" + joint));
  std::vector<int> com_col;
  for (const char* name : {"true_com_x", "true_com_y", "true_com_z"}) com_col.push_back(need(name));
  const int zmp_x = need("zmp_x"), zmp_y = need("zmp_y"), zmp_fz = need("zmp_fz");
  const int true_mass = need("true_payload_mass"), est_mass = need("est_mass");
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(trace_file.string() + ": expected the columns a replay needs, missing " + list +
                     " (a run of an older Counterpoise, which did not log them: run it again)");
  }

  const std::vector<Drawable> boxes = Drawables(robot);
  std::vector<int> feet;
  for (const auto& foot : model.description.feet) feet.push_back(robot.FindLink(foot.link));
  const HandDescription* hand = model.description.payload_hands.empty() ? nullptr : &model.description.payload_hands.front();
  const int hand_link = hand ? robot.FindLink(hand->link) : -1;

  json links = json::array();
  for (const Drawable& box : boxes) {
    links.push_back({{"name", robot.links[box.link].name}, {"kind", box.kind}, {"from", box.from},
                     {"size", {Round(box.size.x()), Round(box.size.y()), Round(box.size.z())}}});
  }
  json frames = {{"t", json::array()}, {"links", json::array()}, {"true_com", json::array()}, {"model_com", json::array()},
                 {"zmp", json::array()}, {"zmp_valid", json::array()}, {"support", json::array()},
                 {"payload", json::array()}, {"true_mass", json::array()}, {"est_mass", json::array()}};
  double next = -1e300;
  double height = 0.0;
  Eigen::VectorXd q(static_cast<Eigen::Index>(q_col.size()));
  for (const auto& row : trace.rows) {
    const double t = row[t_col];
    if (t + 1e-9 < next && &row != &trace.rows.back()) continue;
    next = t + 1.0 / kFrameRate;
    for (std::size_t j = 0; j < q_col.size(); ++j) q[static_cast<Eigen::Index>(j)] = row[q_col[j]];
    Pose base;
    base.translation = {row[base_col[0]], row[base_col[1]], row[base_col[2]]};
    base.rotation = Eigen::Quaterniond(row[base_col[3]], row[base_col[4]], row[base_col[5]], row[base_col[6]]).normalized().toRotationMatrix();
    UpdateKinematics(km, q, base, &data);
    UpdateCenterOfMass(km, {}, &data);
    json poses = json::array();
    for (const Drawable& box : boxes) {
      const Pose world = data.pose[box.link] * box.in_link;
      const Eigen::Quaterniond r(world.rotation);
      for (const double v : {world.translation.x(), world.translation.y(), world.translation.z(), r.w(), r.x(), r.y(), r.z()}) {
        poses.push_back(Round(v));
      }
      height = std::max(height, world.translation.z());
    }
    std::vector<Eigen::Vector2d> sole;
    for (std::size_t f = 0; f < feet.size(); ++f) {
      if (feet[f] < 0) continue;
      for (const auto& p : model.description.feet[f].sole_points) sole.push_back((data.pose[feet[f]] * p).head<2>());
    }
    json polygon = json::array();
    for (const auto& p : Hull(sole)) polygon.push_back({Round(p.x()), Round(p.y())});
    const Eigen::Vector3d payload = hand_link >= 0 ? Eigen::Vector3d(data.pose[hand_link] * hand->basket) : Eigen::Vector3d::Zero();
    frames["t"].push_back(Round(t));
    frames["links"].push_back(poses);
    frames["true_com"].push_back({Round(row[com_col[0]]), Round(row[com_col[1]]), Round(row[com_col[2]])});
    frames["model_com"].push_back({Round(data.com.x()), Round(data.com.y()), Round(data.com.z())});
    frames["zmp"].push_back({Round(row[zmp_x]), Round(row[zmp_y])});
    // A ZMP needs the robot on the ground: the contact threshold of the host's ZMP (10 N).
    frames["zmp_valid"].push_back(row[zmp_fz] > 10.0 ? 1 : 0);
    frames["support"].push_back(polygon);
    frames["payload"].push_back({Round(payload.x()), Round(payload.y()), Round(payload.z())});
    frames["true_mass"].push_back(Round(row[true_mass]));
    const double e = row[est_mass];
    frames["est_mass"].push_back(std::isfinite(e) ? json(Round(e)) : json(nullptr));
  }
  return {{"run", run.string()}, {"model", robot.name}, {"height", Round(std::max(height, 0.5))},
          {"links", links}, {"frames", frames}};
}

json SweepReplay(const fs::path& dir) {
  const fs::path summary = dir / "summary.csv";
  std::error_code ec;
  if (!fs::is_regular_file(summary, ec)) {
    throw InputError(dir.string() + ": expected a sweep folder (one with summary.csv), found " +
                     (fs::is_directory(dir, ec) ? "a folder without it" : "no such folder"));
  }
  std::ifstream in(summary);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream cells(line);
  for (std::string cell; std::getline(cells, cell, ',');) header.push_back(cell);
  // The swept keys and the outcome: the columns before the metrics.
  const auto outcome = std::find(header.begin(), header.end(), "outcome");
  const std::vector<std::string> shown(header.begin(), outcome == header.end() ? header.end() : outcome + 1);
  json runs = json::array();
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream values(line);
    for (std::string cell; std::getline(values, cell, ',');) row.push_back(cell);
    json entry = {{"summary", json::object()}};
    for (std::size_t c = 0; c < shown.size() && c < row.size(); ++c) entry["summary"][shown[c]] = row[c];
    try {
      entry["replay"] = RunReplay(dir / "runs" / row.front());
    } catch (const InputError& e) {
      entry["replay"] = nullptr;
      entry["reason"] = row.size() > 1 && row[1] != "complete" ? row[1] : "no replay";
      std::cerr << "counterpoise: " << row.front() << ": no replay: " << e.what() << "\n";
    }
    runs.push_back(entry);
  }
  if (runs.empty()) throw InputError(summary.string() + ": expected runs, found none");
  return {{"sweep", {{"folder", dir.string()}, {"columns", shown}, {"runs", runs}}}};
}

// The page with the data and the bundled script in it.
std::string Page(const json& replay) {
  const fs::path viewer = DataDir() / "viewer";
  std::error_code ec;
  if (!fs::is_regular_file(viewer / "replay.js", ec)) {
    const std::string why = ReadText(viewer / "unavailable.txt");
    throw RunError("this Counterpoise was built without the replay page" +
                   (why.empty() ? std::string(" (") + (viewer / "replay.js").string() + " is missing)" : ": " + why));
  }
  std::string page = ReadText(viewer / "page.html");
  std::string script = ReadText(viewer / "replay.js");
  std::string text = replay.dump();
  // Neither may close its <script> element early.
  for (std::string* s : {&script, &text}) {
    for (std::size_t i = 0; (i = s->find("</", i)) != std::string::npos; i += 3) s->replace(i, 2, "<\\/");
  }
  const std::size_t data_at = page.find("/*REPLAY_DATA*/");
  const std::size_t script_at = page.find("/*REPLAY_SCRIPT*/");
  CP_CHECK(data_at != std::string::npos && script_at != std::string::npos && data_at < script_at,
           "the page template has its two places");
  return page.substr(0, data_at) + text + page.substr(data_at + 15, script_at - data_at - 15) + script +
         page.substr(script_at + 17);
}

}  // namespace

void AddViewCommands(CLI::App& app, std::vector<Command>* commands) {
  struct Options {
    std::string run, sweep, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* view = app.add_subcommand("view", "write a 3-D replay of a run (or a sweep's runs) as one self-contained HTML page");
  view->add_option("run", o->run, "a result folder of `counterpoise run`");
  view->add_option("--sweep", o->sweep, "a sweep folder: a page listing its runs, each opening its replay");
  view->add_option("--out", o->out, "the HTML file to write (default: RUN/replay.html, DIR/replay.html)");
  commands->push_back({view, [o] {
    if (o->run.empty() == o->sweep.empty()) {
      throw InputError("view: expected a run folder or --sweep DIR, found " + std::string(o->run.empty() ? "neither" : "both"));
    }
    const fs::path source = o->run.empty() ? fs::path(o->sweep) : fs::path(o->run);
    const fs::path out = o->out.empty() ? source / "replay.html" : fs::path(o->out);
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw InputError("--out " + out.string() + ": expected an HTML file to write, found a folder");
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    const json replay = o->run.empty() ? SweepReplay(source) : RunReplay(source);
    if (!fs::is_directory(parent, ec)) throw InputError("--out " + out.string() + ": the folder " + parent.string() + " does not exist");
    const std::string page = Page(replay);
    // Written whole or not at all.
    const fs::path temporary = out.string() + ".tmp";
    {
      std::ofstream file(temporary, std::ios::binary);
      file << page;
      if (!file.flush()) throw InputError("--out " + out.string() + ": cannot be written");
    }
    fs::rename(temporary, out);
    std::cout << out.string() << "\n";
    return 0;
  }});
}

}  // namespace counterpoise::cli
