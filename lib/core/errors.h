#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// The error policy. Every app maps an exception to an exit code (core::runApp):
//   InputError        bad input a user can fix: a wrong config key or type, a missing or corrupt
//                     file, a malformed dataset or episode, shapes that do not fit. Exit 2. The
//                     message names the file, key or episode.
//   ConfigError       an InputError about the configuration; names the key path and its source.
//   EnvironmentError  the machine failed us: a file cannot be written (disk full, permissions),
//                     a library cannot initialise. Exit 1; the message says what failed.
//   programmer error  a broken internal contract (wrong tensor shape between our own modules, an
//                     impossible state): TORCH_CHECK / std::logic_error. Exit 1.
// Anything else that escapes (std::runtime_error, c10::Error) is a runtime failure: exit 1.
// std::invalid_argument is not used: a caller's bad argument is either an InputError (it came
// from outside) or a programmer error (it came from our own code).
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

/// The environment failed (I/O, resources, a library that cannot initialise). Exit code 1.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitBadInput = 2;

/// The exit code the policy above gives `e`: kExitBadInput for an InputError, kExitRuntimeError
/// for anything else (runApp's, and each `navigate_step --serve` reply's).
inline int exitCodeOf(const std::exception& e) {
  return dynamic_cast<const InputError*>(&e) ? kExitBadInput : kExitRuntimeError;
}

}  // namespace smartway::core
