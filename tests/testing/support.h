#pragma once
// Helpers shared by the tests: a fresh temporary folder per test, the paths of build/bin and
// ../shared, and running a binary to check its exit code and output.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

// SMARTWAY_TEST_ASAN: AddressSanitizer's allocator replaces glibc's, so tests of glibc's heap or
// of resident memory skip (GCC says ASan is on with __SANITIZE_ADDRESS__, clang 14 with
// __has_feature).
#if defined(__SANITIZE_ADDRESS__)
#define SMARTWAY_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SMARTWAY_TEST_ASAN 1
#endif
#endif

namespace smartway::testing {

/// A new empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// build/bin (from SMARTWAY_BIN, set by ctest).
std::filesystem::path binDir();
/// The project root (tests run from it).
std::filesystem::path projectRoot();
/// ../shared/data/<relative>, or empty when ../shared is absent.
std::filesystem::path sharedData(const std::string& relative);
/// tests/fuzz/corpus/<harness>: the fuzzers' committed inputs, which unit tests replay.
std::filesystem::path fuzzCorpus(const std::string& harness);
/// A checkpoint fuzz input as its parser sees it: the file without its first byte (which picks
/// the harness's parser: odd, checkpoint; even, {name: tensor} weights).
std::string checkpointFuzzInput(const std::string& name);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
/// Runs a shell command line and captures its output.
CommandResult runCommand(const std::string& command_line);
/// The Python with Debian's python3-torch/h5py/scipy: $SMARTWAY_PYTHON, else /usr/bin/python3
/// (a pyenv or venv python3 earlier on PATH lacks the apt packages).
std::string python();
/// A command line run in the background (by /bin/sh, which execs it, so pid() is the command's
/// own), stdout and stderr to `log`, with `env` ("NAME=value") added to its environment. The kill
/// tests use it: start, wait a while or until it kills itself, SIGKILL, resume.
class BackgroundProcess {
 public:
  BackgroundProcess(const std::string& command_line, const std::filesystem::path& log,
                    const std::vector<std::string>& env = {});
  ~BackgroundProcess();  // kills and reaps it if it still runs
  BackgroundProcess(const BackgroundProcess&) = delete;
  BackgroundProcess& operator=(const BackgroundProcess&) = delete;
  /// Waits up to `timeout_s` for it to end. Returns its exit code, 128 + the signal that ended it,
  /// or -1 if it still runs.
  int waitFor(double timeout_s);
  /// SIGKILLs it if it still runs and reaps it. Returns true if the kill ended it.
  bool kill();

 private:
  int pid_ = -1;
  int status_ = -1;  // set once reaped
};

/// Runs `command_line` (stdout and stderr to `log`) with SMARTWAY_KILL_AT=`kill_at` (core/fault.h)
/// and waits up to `timeout_s`: its exit code, 128 + SIGKILL when the kill point ended it, or -1
/// if it still ran (it is then killed).
int runToKillPoint(const std::string& command_line, const std::filesystem::path& log,
                   const std::string& kill_at, double timeout_s);
/// Starts `command_line` and SIGKILLs it after `delay_ms`: true if the kill ended it, false if it
/// had already finished.
bool killAfter(const std::string& command_line, const std::filesystem::path& log, int delay_ms);

/// What `f` throws as an E (its what()), or "" when it returns; another exception passes.
template <class E>
std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

/// Writes text to a file (creating folders).
void writeText(const std::filesystem::path& path, const std::string& text);

/// This process's resident memory in kB (VmRSS), and its peak (VmHWM) since the process began
/// or since resetPeakResident (false where the kernel cannot reset it).
long residentKb();
long peakResidentKb();
bool resetPeakResident();
/// This process's thread count (/proc/self/task).
size_t processThreads();
/// processThreads() once it is at most `at_most`, or after `timeout_s`, whichever comes first:
/// threads told to exit leave /proc a little later.
size_t processThreadsSettledTo(size_t at_most, double timeout_s = 5.0);

}  // namespace smartway::testing

/// Skips the test with a clear message when a ../shared/data file is missing.
#define SMARTWAY_REQUIRE_SHARED(var, relative)                                 \
  const std::filesystem::path var = ::smartway::testing::sharedData(relative); \
  if ((var).empty()) GTEST_SKIP() << "../shared/data/" << (relative) << " is absent"
