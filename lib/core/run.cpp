#include "core/run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace smartway::core {
namespace fs = std::filesystem;

namespace {
ThreadCountSink thread_count_sink = nullptr;  // constant-initialised: safe from static initialisers
}  // namespace

void setThreadCountSink(ThreadCountSink sink) { thread_count_sink = sink; }

int applyThreadCount(int threads) {
  if (threads < 0)
    throw InputError("--threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
  const int n =
      threads == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : threads;
  return thread_count_sink ? thread_count_sink(n) : n;
}

void setupLogging(const std::string& level, const fs::path& log_file) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off")
    throw InputError("--log-level must be one of trace, debug, info, warn, error, off; got '" +
                     level + "'");
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
  if (!log_file.empty()) {
    fs::create_directories(log_file.parent_path());
    sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string(), false));
  }
  auto logger = std::make_shared<spdlog::logger>("smartway", sinks.begin(), sinks.end());
  logger->set_level(lvl);
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

namespace {
// Takes DIR/.lock for this process (see Run). Returns the descriptor to keep open, or -1 for a
// worker the lock holder started itself (data-parallel training's ranks share its folder): the
// holder leaves SMARTWAY_RUN_LOCK=<pid>:<dir> in its environment for its children.
int lockRunFolder(const fs::path& dir, const std::string& app) {
  fs::create_directories(dir);
  const std::string key = fs::weakly_canonical(dir).string();
  if (const char* held = std::getenv("SMARTWAY_RUN_LOCK"))
    if (std::string(held) == std::to_string(::getppid()) + ":" + key) return -1;
  const fs::path path = dir / ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw EnvironmentError("cannot create " + path.string() + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char holder[128] = {0};
    const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
    ::close(fd);
    std::string who = n > 0 ? std::string(holder, static_cast<size_t>(n)) : "another process";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    throw InputError("run folder " + dir.string() + " is in use by " + who +
                     "; wait for it to finish or choose another --out");
  }
  const std::string me = "pid " + std::to_string(::getpid()) + " (" + app + ")\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
    spdlog::warn("cannot record the pid in {}", path.string());
  ::setenv("SMARTWAY_RUN_LOCK", (std::to_string(::getpid()) + ":" + key).c_str(), 1);
  return fd;
}

// Removes the temporaries (".<name>.tmp.<pid>.<n>", see writeAtomic) that killed processes left in
// the run folder and its subfolders. A live pid's are kept: it may be a worker still writing.
void removeStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it.depth() >= 1) it.disable_recursion_pending();
    const std::string name = it->path().filename().string();
    const auto tmp = name.rfind(".tmp.");
    if (name.empty() || name[0] != '.' || tmp == std::string::npos || !it->is_regular_file(ec))
      continue;
    const long pid = std::strtol(name.c_str() + tmp + 5, nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
      spdlog::debug("removed {} (left by a killed process)", it->path().string());
    }
  }
}

Config loadConfig(const CommonOptions& o) {
  return o.config_path.empty() ? Config::empty(o.overrides)
                               : Config::fromFile(o.config_path, o.overrides);
}
}  // namespace

Run::Run(const CommonOptions& options, std::string app_name)
    : app_name_(std::move(app_name)),
      config_(loadConfig(options)),
      out_dir_(options.out_dir),
      out_is_file_(options.out_is_file) {
  if (!out_dir_.empty() && !out_is_file_) {
    lock_fd_ = lockRunFolder(out_dir_, app_name_);
    if (lock_fd_ >= 0) removeStaleTemporaries(out_dir_);
  }
  setupLogging(options.log_level,
               out_dir_.empty() || options.out_is_file ? fs::path() : out_dir_ / "log.txt");
  // --threads wins over the config's `threads`; both default to all cores.
  const int from_config = config_.root().getInt("threads", 0, Bounds::between(0, 1024));
  threads_ = applyThreadCount(options.threads >= 0 ? options.threads : from_config);
  spdlog::info("{}: config {}, {} thread(s){}", app_name_,
               options.config_path.empty() ? "<defaults>" : options.config_path, threads_,
               out_dir_.empty() ? "" : ", run folder " + out_dir_.string());
}

Run::~Run() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void Run::finishConfig() { finishConfigGuarding(nullptr); }

void Run::finishConfig(const ResultSettingsOptions& resumed_results) {
  finishConfigGuarding(&resumed_results);
}

void Run::finishConfigGuarding(const ResultSettingsOptions* resumed_results) {
  config_.checkAllKeysUsed();
  if (!hasOutDir() || out_is_file_) return;
  if (resumed_results)
    guardResultSettings(out_dir_, *resumed_results, resultSettings(config_, *resumed_results));
  writeFileAtomic(out_dir_ / "config.yaml", config_.resolvedYaml());
}

template <class T>
AppFlags& AppFlags::addOption(const std::string& name, T& value, const std::string& help) {
  last_ = cli_.add_option(name, value, help);
  return *this;
}
AppFlags& AppFlags::option(const std::string& name, std::string& value, const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::option(const std::string& name, std::filesystem::path& value,
                           const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::option(const std::string& name, int& value, const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::option(const std::string& name, std::int64_t& value, const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::option(const std::string& name, std::uint64_t& value, const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::option(const std::string& name, double& value, const std::string& help) {
  return addOption(name, value, help);
}
AppFlags& AppFlags::flag(const std::string& name, bool& value, const std::string& help) {
  last_ = cli_.add_flag(name, value, help);
  return *this;
}
AppFlags& AppFlags::required() {
  if (!last_) throw std::logic_error("AppFlags::required() before any flag");
  last_->required();
  return *this;
}
AppFlags& AppFlags::range(std::int64_t min, std::int64_t max) {
  if (!last_) throw std::logic_error("AppFlags::range() before any flag");
  last_->check(CLI::Range(min, max));
  return *this;
}

int runApp(const std::string& name, const std::string& description, int argc, char** argv,
           const std::function<void(AppFlags&)>& add_flags, const std::function<int(Run&)>& body,
           bool out_is_file, const std::vector<ConfigFlag>& config_flags) {
  CLI::App cli{description, name};
  CommonOptions options;
  options.out_is_file = out_is_file;
  options.threads = -1;  // "not given": the config decides
  cli.add_option("--config", options.config_path, "YAML config file")->check(CLI::ExistingFile);
  cli.add_option("--set", options.overrides, "Override a config value: KEY=VALUE (repeatable)")
      ->allow_extra_args(false);
  cli.add_option("--out", options.out_dir,
                 out_is_file ? "Output file" : "Run folder (config.yaml, log.txt, results)");
  cli.add_option("--threads", options.threads,
                 "CPU threads (0 = all cores; default: config or all)");
  cli.add_option("--log-level", options.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  std::vector<std::string> flag_values(config_flags.size());
  std::vector<bool> switches(config_flags.size());
  for (size_t i = 0; i < config_flags.size(); ++i) {
    const auto& f = config_flags[i];
    const std::string help = f.help + " (config: " + f.key + ")";
    if (f.is_switch) {
      cli.add_flag_function(
          f.flag, [&switches, i](std::int64_t) { switches[i] = true; }, help);
    } else {
      cli.add_option(f.flag, flag_values[i], help);
    }
  }
  AppFlags app_flags(cli);
  if (add_flags) add_flags(app_flags);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    return kExitBadInput;
  }
  // A write past `ulimit -f` then fails with EFBIG and a message, instead of SIGXFSZ killing us.
  ::signal(SIGXFSZ, SIG_IGN);
  for (size_t i = 0; i < config_flags.size(); ++i) {
    if (config_flags[i].is_switch && switches[i])
      options.overrides.push_back(config_flags[i].key + "=true");
    if (!config_flags[i].is_switch && !flag_values[i].empty())
      options.overrides.push_back(config_flags[i].key + "=" + flag_values[i]);
  }
  try {
    Run run(options, name);
    return body(run);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return exitCodeOf(e);
  }
}

}  // namespace smartway::core
