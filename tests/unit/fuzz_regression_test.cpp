// Every input a fuzzer ever failed on (tests/fuzz/regressions/<target>/), and every seed of its
// corpus, replayed through the same harness as the fuzz targets: a loader that regresses fails
// here in every build, and under the sanitizers in the asan one.
#include "fuzz_harness.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "test_util.h"

namespace counterpoise {
namespace {

namespace fs = std::filesystem;
using Harness = std::function<void(const std::uint8_t*, std::size_t)>;

// Replays every file under tests/fuzz/<kind>/<target>/; returns how many there were.
int Replay(const std::string& kind, const std::string& target, const Harness& harness) {
  const fs::path dir = testing::SourcePath("tests/fuzz/" + kind + "/" + target);
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.is_regular_file() && entry.path().filename() != "README.md") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    const std::string bytes = testing::ReadText(file);
    SCOPED_TRACE(file.string());
    try {
      harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << kind << " input " << file.filename() << ": " << e.what();
    }
  }
  return static_cast<int>(files.size());
}

void ReplayTarget(const std::string& target, const Harness& harness) {
  EXPECT_GT(Replay("corpus", target, harness), 0) << "no seed corpus for " << target;
  Replay("regressions", target, harness);
}

TEST(FuzzRegressions, ExperimentConfig) { ReplayTarget("experiment_config", fuzz::FuzzExperimentConfig); }
TEST(FuzzRegressions, Urdf) { ReplayTarget("urdf", fuzz::FuzzUrdf); }
TEST(FuzzRegressions, CsvLog) { ReplayTarget("csv_log", fuzz::FuzzCsvLog); }

// Accepted and refused inputs alike pass quietly: only a broken promise is a failure.
TEST(FuzzRegressions, ValidAndRefusedInputsPass) {
  const std::string log = std::string("\x00", 1) + "t,fx,fy,fz,tx,ty,tz,gx,gy,gz\n0,1,2,3,4,5,6,7,8,9\n";
  EXPECT_NO_THROW(fuzz::FuzzCsvLog(reinterpret_cast<const std::uint8_t*>(log.data()), log.size()));
  const std::string urdf = "<robot name='r'><link name='a'/></robot>";
  EXPECT_NO_THROW(fuzz::FuzzUrdf(reinterpret_cast<const std::uint8_t*>(urdf.data()), urdf.size()));
  const std::string garbage = "plant: [";
  EXPECT_NO_THROW(fuzz::FuzzExperimentConfig(reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size()));
}

}  // namespace
}  // namespace counterpoise
