// One seed per run, split into named substreams.
//
// Each sensor and noise source draws from its own stream, derived from (seed, name) alone, so
// changing the estimator or the controller never changes the noise a sensor sees: the arms of an
// ablation study share their random numbers.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace counterpoise {

class RandomStreams {
 public:
  explicit RandomStreams(std::uint64_t seed) : seed_(seed) {}

  /// A generator seeded from (seed, name): the same name always gives the same sequence.
  std::mt19937_64 Stream(const std::string& name) const;

  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_;
};

}  // namespace counterpoise
