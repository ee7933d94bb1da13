// The three tiers of errors (docs/architecture.md, "Errors"):
//  1. CP_CHECK: an always-on check of an internal invariant; a failure is a bug in Counterpoise.
//  2. InputError: bad user input (config, arguments, files, plugins). The message says what, where,
//     what was expected and what was found. The command line exits with code 2.
//  3. Numerical outcomes of a run (a fall, an integrator failure) are not exceptions: they are
//     reported as a run Outcome with a message, and the command line exits with code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace counterpoise {

/// Bad input from the user: a config file, a command-line argument, a data file or a plugin.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that could not go on for a reason that is not the user's input (exit code 1).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file, int line,
                                    const std::string& message);
}  // namespace detail

}  // namespace counterpoise

/// Always-on internal invariant check; throws std::logic_error naming the condition and the place.
#define CP_CHECK(condition, message)                                                      \
  do {                                                                                    \
    if (!(condition)) {                                                                   \
      ::counterpoise::detail::ThrowCheckFailure(#condition, __FILE__, __LINE__, message); \
    }                                                                                     \
  } while (false)
