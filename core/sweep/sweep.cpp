#include "core/sweep/sweep.h"

#include <filesystem>

#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/sweep/sweep_expansion.h"
#include "core/sweep/sweep_file.h"

namespace counterpoise {

std::string Sweep::Describe(const SweepRun& run) const {
  std::string text;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    text += (c ? ", " : "") + columns[c] + "=" + run.labels[c];
  }
  return text.empty() ? "the base experiment" : text;
}

Sweep LoadSweep(const std::string& file, const std::vector<std::string>& overrides) {
  const detail::SweepReader reader(file);
  const YAML::Node root = LoadYamlFile(file);
  if (!root.IsMap()) reader.Fail(root, "(top level)", "a map of keys", detail::DescribeNode(root));
  const std::filesystem::path sweep_dir = std::filesystem::absolute(file).parent_path();

  detail::SweepSections sections = detail::ReadSections(reader, root);
  Sweep sweep;
  sweep.file = file;
  sweep.overrides = overrides;
  sweep.description = sections.description;
  sweep.time_limit_s = sections.time_limit_s;
  sweep.base_file = detail::ReadBase(reader, sections.base, sweep_dir).string();
  if (sections.seeds.IsDefined()) sections.axes.push_back(detail::ReadSeeds(reader, sections.seeds));
  sweep.columns = detail::SweptColumns(file, sections.axes, sections.set_keys);
  const auto excludes = detail::ReadExcludes(reader, sections.exclude, sweep.columns, sections.axes);
  detail::ExpandRuns(sections, excludes, sweep_dir, &sweep);
  return sweep;
}

}  // namespace counterpoise
