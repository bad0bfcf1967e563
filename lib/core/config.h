#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Typed configuration from YAML.
//
// A Config is a YAML tree plus bookkeeping: which file (or which --set) each key came from and
// which keys the program read. Typed structs read themselves field by field through a
// ConfigSection; every read checks the type and the range and records the value actually used
// (defaults included) in the resolved tree that the run folder keeps. After parsing, Config::
// checkAllKeysUsed() turns any key nobody read (a typo, a stale option) into an error.
//
// Includes: a map with an `include: other.yaml` key starts from that file (path relative to the
// including file); its sibling keys override the included ones.
// Overrides: `--set a.b.c=value`; the value is parsed as YAML (`3`, `true`, `[1, 2]`, `text`).
//
// Every problem is a ConfigError (exit code 2) whose message names the key path and its source.
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/errors.h"

namespace smartway::core {

/// Closed interval a numeric field must lie in.
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;

  static Bounds any() { return {}; }
  static Bounds between(double lo, double hi) { return {lo, hi, false}; }
  static Bounds atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false}; }
  static Bounds positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  bool contains(double v) const { return (min_exclusive ? v > min : v >= min) && v <= max; }
  std::string describe() const;
};

class ConfigSection;

/// Thread safety: not shared between threads: reads record which keys were used.
class Config {
 public:
  /// Loads `path`, resolves includes and applies `overrides` ("a.b=value" each).
  static Config fromFile(const std::string& path, const std::vector<std::string>& overrides = {});
  /// Same from text; `source` names it in messages.
  static Config fromString(const std::string& yaml, const std::string& source = "<string>",
                           const std::vector<std::string>& overrides = {});
  /// An empty config: every section takes its defaults (overrides still apply).
  static Config empty(const std::vector<std::string>& overrides = {});

  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  ~Config();

  /// The whole tree as a section.
  ConfigSection root() const;
  /// Throws ConfigError listing every key that no section read, with its source.
  void checkAllKeysUsed() const;
  /// The values the program used, defaults included, as YAML text (of one top-level section
  /// when `section` is given).
  std::string resolvedYaml(const std::string& section = "") const;
  /// The same values flattened: "a.b.c" -> the value as YAML text (a list in flow style,
  /// "[1, 2]"; an empty map "{}"), in key order.
  std::map<std::string, std::string> resolvedLeaves() const;
  /// The file the config was loaded from ("" for strings and empty configs).
  const std::string& sourcePath() const;

  struct State;

 private:
  explicit Config(std::shared_ptr<State> state);
  std::shared_ptr<State> state_;
};

/// A map inside a Config, addressed by its key path ("camera.rgb").
class ConfigSection {
 public:
  /// A nested section; absent means empty (all defaults). Not a map: ConfigError.
  ConfigSection section(const std::string& key) const;
  bool has(const std::string& key) const;
  /// Keys present in this section, in file order (for maps of named entries).
  std::vector<std::string> keys() const;
  /// "a.b.key" for messages.
  std::string pathOf(const std::string& key) const;

  // Optional fields: the default applies when the key is absent.
  double getDouble(const std::string& key, double fallback, Bounds bounds = Bounds::any()) const;
  int getInt(const std::string& key, int fallback, Bounds bounds = Bounds::any()) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key, const std::string& fallback) const;
  /// A string restricted to `choices`.
  std::string getChoice(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& choices) const;
  /// One of an enum's values, by its name in the enum's table (core/enum_names.h).
  template <typename E, std::size_t N>
  E getEnum(const std::string& key, E fallback, const EnumName<E> (&table)[N]) const {
    return *enumFromName(table, getChoice(key, enumName(table, fallback), enumNames(table)));
  }
  std::vector<double> getDoubles(const std::string& key, const std::vector<double>& fallback,
                                 Bounds bounds = Bounds::any()) const;
  std::vector<int> getInts(const std::string& key, const std::vector<int>& fallback,
                           Bounds bounds = Bounds::any()) const;
  std::vector<std::string> getStrings(const std::string& key,
                                      const std::vector<std::string>& fallback) const;

  // Required fields: absent is a ConfigError.
  double requireDouble(const std::string& key, Bounds bounds = Bounds::any()) const;
  int requireInt(const std::string& key, Bounds bounds = Bounds::any()) const;
  std::string requireString(const std::string& key) const;

  /// Raises a ConfigError about `key` (for cross-field checks done by the caller).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  friend class Config;
  ConfigSection(std::shared_ptr<Config::State> state, std::vector<std::string> path)
      : state_(std::move(state)), path_(std::move(path)) {}
  std::shared_ptr<Config::State> state_;
  std::vector<std::string> path_;
};

}  // namespace smartway::core
