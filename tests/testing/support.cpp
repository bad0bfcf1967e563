#include "testing/support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>

namespace smartway::testing {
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

void writeText(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

}  // namespace smartway::testing
