#pragma once
// Error kinds every app maps to an exit code: bad input (a user can fix it) exits 2,
// anything else that goes wrong at run time exits 1.
#include <stdexcept>
#include <string>

namespace smartway::core {

/// Bad input: a wrong config key or type, a missing file, a malformed dataset. Exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration problem; the message names the key path and the file it came from.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace smartway::core
