// Sensor noise: white noise, a constant bias and quantization, each sensor on its own stream.
#pragma once

#include <cmath>
#include <random>

#include "core/framework/config.h"

namespace counterpoise {

struct NoiseConfig {
  double white = 0.0;     ///< standard deviation of zero-mean Gaussian noise
  double bias = 0.0;      ///< constant offset
  double quantum = 0.0;   ///< resolution; 0 for none

  template <class A>
  void Visit(A& a) {
    a("white", white, Doc("standard deviation of Gaussian white noise").Min(0));
    a("bias", bias, Doc("constant offset added to every reading"));
    a("quantum", quantum, Doc("resolution the reading is rounded to (0: none)").Min(0));
  }
};

/// Applies a NoiseConfig to readings, drawing on one random stream.
class NoiseSource {
 public:
  NoiseSource(const NoiseConfig& config, std::mt19937_64 stream)
      : config_(config), stream_(std::move(stream)) {}

  double Apply(double value) {
    double v = value + config_.bias;
    if (config_.white > 0) v += config_.white * normal_(stream_);
    if (config_.quantum > 0) v = config_.quantum * std::round(v / config_.quantum);
    return v;
  }

 private:
  NoiseConfig config_;
  std::mt19937_64 stream_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace counterpoise
