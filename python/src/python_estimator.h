// Payload estimators written in Python: a class registered under a name, built per run and hand
// from its config, called on every wrist sample (docs/python.md).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "core/framework/types.h"

namespace counterpoise::python {

/// What `update(sample)` receives: the screened wrist sample and the known tool beyond the sensor.
struct PythonSample {
  WristSample sample;
  double tool_mass = 0.0;  ///< NaN when the plant (or the log) does not know the tool
  Eigen::Vector3d tool_com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d tool_inertia = Eigen::Matrix3d::Zero();
};

/// Registers `cls` as estimator `name`; `config` maps each key to its default, whose Python type
/// (bool, int, float, str, a list of numbers) is the key's type. The registry keeps `cls` for the
/// rest of the process. Throws InputError for a taken name or a default of another type.
void RegisterEstimator(const std::string& name, const pybind11::object& cls, const pybind11::dict& config,
                       const std::string& description, bool needs_motion);

/// Where what is registered now comes from: the `.py` plugin being loaded, else "python".
void SetOrigin(const std::string& origin);

/// How many estimators have been registered from Python so far.
int RegisteredCount();

/// "FILE:LINE: Type: message" of the Python exception `e`, at the innermost frame of its traceback.
std::string DescribePythonError(const pybind11::error_already_set& e);

}  // namespace counterpoise::python
