// libFuzzer entry point; the body lives in fuzz_harness.cpp (scripts/fuzz runs it).
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  counterpoise::fuzz::FuzzExperimentConfig(data, size);
  return 0;
}
