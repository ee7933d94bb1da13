// The bodies of the libFuzzer targets (tests/fuzz/*_fuzzer.cpp), shared with the unit test that
// replays every input a fuzzer ever failed on (tests/unit/fuzz_regression_test.cpp), so that each
// finding stays a regression test in every build, sanitized or not.
//
// Each body feeds arbitrary bytes to a loader. Bad input must end in InputError (the command
// line's exit code 2); any other exception escapes as a failure, and so does a result that breaks
// what the loader promises (FuzzViolation). Memory errors are the sanitizers' to catch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>

namespace counterpoise::fuzz {

/// An input the loader accepted although its result breaks a documented property.
class FuzzViolation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// An experiment file (YAML) read like `counterpoise validate` reads one. Lines "#set KEY=VALUE"
/// (YAML comments) are applied as --set overrides. An accepted config's resolved form must read
/// back to itself.
void FuzzExperimentConfig(const std::uint8_t* data, std::size_t size);

/// A URDF document. An accepted robot must be a tree with finite numbers that the kinematics
/// code can walk.
void FuzzUrdf(const std::uint8_t* data, std::size_t size);

/// A wrist log and a trace.csv, both from the same bytes (the first byte's low bit: whether the
/// estimator needs the motion columns). Accepted samples must be finite and in time order.
void FuzzCsvLog(const std::uint8_t* data, std::size_t size);

}  // namespace counterpoise::fuzz
