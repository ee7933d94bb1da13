#include "core/sweep/sweep.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "core/framework/errors.h"

namespace counterpoise {
namespace {

constexpr long kMaxShards = 999999;

// "I/N" checked; what is wrong with it, or empty when it is a slice.
std::string ShardProblem(long index, long count) {
  if (count < 1) return "N = " + std::to_string(count) + " (expected N >= 1)";
  if (index < 1) return "I = " + std::to_string(index) + " (expected I >= 1)";
  if (index > count) return "I = " + std::to_string(index) + " > N = " + std::to_string(count);
  if (count > kMaxShards) return "N = " + std::to_string(count) + " (expected N <= " + std::to_string(kMaxShards) + ")";
  return {};
}

}  // namespace

Shard ParseShard(const std::string& text, const std::string& where) {
  const std::string expected = where + ": expected I/N, two integers with 1 <= I <= N (slice I of N, e.g. 2/8), found '" +
                               text + "'";
  const auto slash = text.find('/');
  auto number = [](const std::string& s, long* out) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *out = std::stol(s);
    return true;
  };
  long index = 0, count = 0;
  if (slash == std::string::npos || text.find('/', slash + 1) != std::string::npos) {
    throw InputError(expected + " (not of the form I/N)");
  }
  if (!number(text.substr(0, slash), &index) || !number(text.substr(slash + 1), &count)) {
    throw InputError(expected + " (I and N must be non-negative integers of at most 6 digits)");
  }
  if (const std::string problem = ShardProblem(index, count); !problem.empty()) {
    throw InputError(expected + ": " + problem);
  }
  return Shard{static_cast<int>(index), static_cast<int>(count)};
}

std::optional<Shard> ShardFromSlurmEnvironment() {
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (count == nullptr || *count == '\0') return std::nullopt;
  // The slice stands in for --shard, so the messages name both.
  const std::string where = "--shard (not given; taken from the Slurm job array's SLURM_ARRAY_TASK_* variables)";
  auto read = [&](const char* name, bool required, long fallback) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') {
      if (required) {
        throw InputError(where + ": expected " + name + " to be set with SLURM_ARRAY_TASK_COUNT, found it unset" +
                         " (pass --shard I/N outside a Slurm job array task)");
      }
      return fallback;
    }
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(value, &end, 10);
    if (end == value || *end != '\0' || errno == ERANGE || v < 0 || v > 1000000000L) {
      throw InputError(where + ": " + name + ": expected a non-negative integer, found '" + value + "'");
    }
    return v;
  };
  const long n = read("SLURM_ARRAY_TASK_COUNT", true, 0);
  const long id = read("SLURM_ARRAY_TASK_ID", true, 0);
  const long min = read("SLURM_ARRAY_TASK_MIN", true, 0);
  // Unset: steps of 1; a step of 0 (meaningless) is taken as 1 too, as it always was.
  const long step = std::max(1L, read("SLURM_ARRAY_TASK_STEP", false, 1));
  const std::string variables = "SLURM_ARRAY_TASK_ID=" + std::to_string(id) + ", SLURM_ARRAY_TASK_MIN=" +
                                std::to_string(min) + ", SLURM_ARRAY_TASK_STEP=" + std::to_string(step) +
                                ", SLURM_ARRAY_TASK_COUNT=" + std::to_string(n);
  if (id < min || (id - min) % step != 0) {
    throw InputError(where + ": expected a task id MIN + k * STEP, found " + variables +
                     "; pass --shard I/N");
  }
  const long index = (id - min) / step + 1;
  if (const std::string problem = ShardProblem(index, n); !problem.empty()) {
    throw InputError(where + ": expected a slice I/N with 1 <= I <= N, found " + std::to_string(index) + "/" +
                     std::to_string(n) + ": " + problem + " (I = (ID - MIN) / STEP + 1, N = COUNT; " + variables +
                     "); pass --shard I/N");
  }
  return Shard{static_cast<int>(index), static_cast<int>(n)};
}

}  // namespace counterpoise
