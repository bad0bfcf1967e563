#include "testing/support.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

namespace smartway::testing {

namespace {
// Precision `auto` resolves as on a CPU without native bf16 whatever the host (core/cpu.h), so
// the suite's results do not depend on which machine runs it; the apps a test starts inherit it.
// A value already set (to test the other case) is kept.
[[maybe_unused]] const bool kPinnedCpu = [] { return setenv("SMARTWAY_CPU_BF16", "0", 0) == 0; }();
}  // namespace

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->name()) : "test";
  path_ = fs::temp_directory_path() /
          ("smartway_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

fs::path binDir() {
  const char* env = std::getenv("SMARTWAY_BIN");
  return env ? fs::path(env) : fs::current_path() / "build" / "bin";
}

fs::path projectRoot() {
  const char* env = std::getenv("SMARTWAY_ROOT");
  return env ? fs::path(env) : fs::current_path();
}

fs::path sharedData(const std::string& relative) {
  const fs::path p = projectRoot() / ".." / "shared" / "data" / relative;
  return fs::exists(p) ? p : fs::path();
}

fs::path fuzzCorpus(const std::string& harness) {
  return projectRoot() / "tests/fuzz/corpus" / harness;
}

std::string checkpointFuzzInput(const std::string& name) {
  const fs::path path = fuzzCorpus("checkpoint") / name;
  std::ifstream in(path, std::ios::binary);
  if (!in) ADD_FAILURE() << "cannot read " << path;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes.empty() ? bytes : bytes.substr(1);
}

CommandResult runCommand(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = ::popen((command_line + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string python() {
  if (const char* env = std::getenv("SMARTWAY_PYTHON")) return env;
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

BackgroundProcess::BackgroundProcess(const std::string& command_line, const fs::path& log,
                                     const std::vector<std::string>& env) {
  const std::string script = "exec " + command_line + " >> '" + log.string() + "' 2>&1";
  pid_ = ::fork();
  if (pid_ == 0) {
    for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
    ::execl("/bin/sh", "sh", "-c", script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
}

BackgroundProcess::~BackgroundProcess() { kill(); }

int BackgroundProcess::waitFor(double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (status_ < 0 && pid_ > 0) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(status)     ? WEXITSTATUS(status)
                : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                      : 255;
      break;
    }
    if (r < 0 || std::chrono::steady_clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return status_;
}

bool BackgroundProcess::kill() {
  if (pid_ <= 0 || status_ >= 0) return false;
  if (waitFor(0) >= 0) return false;  // it had ended by itself
  ::kill(pid_, SIGKILL);
  return waitFor(30) == 128 + SIGKILL;
}

int runToKillPoint(const std::string& command_line, const fs::path& log, const std::string& kill_at,
                   double timeout_s) {
  BackgroundProcess p(command_line, log, {"SMARTWAY_KILL_AT=" + kill_at});
  return p.waitFor(timeout_s);
}

bool killAfter(const std::string& command_line, const fs::path& log, int delay_ms) {
  BackgroundProcess p(command_line, log);
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  return p.kill();
}

void writeText(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

namespace {
long statusKb(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
  return -1;
}
}  // namespace

long residentKb() { return statusKb("VmRSS:"); }
long peakResidentKb() { return statusKb("VmHWM:"); }
bool resetPeakResident() {
  return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5");
}

size_t processThreads() {
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator("/proc/self/task"),
                                           std::filesystem::directory_iterator{}));
}

size_t processThreadsSettledTo(size_t at_most, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  size_t n = processThreads();
  while (n > at_most && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    n = processThreads();
  }
  return n;
}

}  // namespace smartway::testing
