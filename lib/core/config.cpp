#include "core/config.h"

#include "core/atomic_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <type_traits>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace smartway::core {
namespace fs = std::filesystem;

namespace {
// The shortest text that reads back as `v`: "-1" for an integer key, not "-1.000000".
std::string shortestNumber(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}
}  // namespace

std::string Bounds::describe() const {
  return (min_exclusive ? "(" : "[") + shortestNumber(min) + ", " + shortestNumber(max) + "]";
}

struct Config::State {
  YAML::Node tree = YAML::Node(YAML::NodeType::Map);
  YAML::Node resolved = YAML::Node(YAML::NodeType::Map);
  std::string source_path;
  std::string default_source;
  std::map<std::string, std::string> key_sources;  // dotted path -> file or "--set ..."
  std::set<std::string> used;                      // dotted paths read by some section

  std::string sourceOf(const std::string& dotted) const {
    // The longest recorded prefix wins: a key inherits its parent's source.
    std::string probe = dotted;
    while (true) {
      auto it = key_sources.find(probe);
      if (it != key_sources.end()) return it->second;
      const auto dot = probe.rfind('.');
      if (dot == std::string::npos) return default_source;
      probe.resize(dot);
    }
  }
};

namespace {

std::string joinPath(const std::vector<std::string>& parts, const std::string& last = "") {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ".") + p;
  if (!last.empty()) out += (out.empty() ? "" : ".") + last;
  return out;
}

[[noreturn]] void raise(const Config::State& state, const std::string& dotted,
                        const std::string& what) {
  throw ConfigError("config error in " + state.sourceOf(dotted) + ": key '" + dotted +
                    "': " + what);
}

// A map key as text. YAML allows a list or a map as a key ("[a, b]: 1"); a config does not.
std::string keyText(const YAML::Node& key, const std::string& source, const std::string& prefix) {
  if (!key.IsScalar())
    throw ConfigError(
        "config error in " + (source.empty() ? std::string("<config>") : source) + ": a key" +
        (prefix.empty() ? std::string(" at the top level") : " under '" + prefix + "'") +
        " is a list or a map; keys must be plain words");
  return key.Scalar();
}

void recordSources(const YAML::Node& node, const std::string& prefix, const std::string& source,
                   std::map<std::string, std::string>& sources) {
  if (!prefix.empty()) sources[prefix] = source;
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string key = keyText(kv.first, source, prefix);
    recordSources(kv.second, prefix.empty() ? key : prefix + "." + key, source, sources);
  }
}

// Deep-merges `over` onto `base` (maps merge key by key, anything else replaces).
YAML::Node merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = keyText(kv.first, "", "");
    out[key] = out[key] ? merge(out[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

YAML::Node parseText(const std::string& text, const std::string& source) {
  try {
    YAML::Node node = YAML::Load(text);
    if (node.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) throw ConfigError("config error in " + source + ": top level must be a map");
    return node;
  } catch (const YAML::Exception& e) {
    throw ConfigError("config error in " + source + ": invalid YAML: " + e.what());
  }
}

// Replaces every `include:` by the included file merged under its siblings; records sources.
YAML::Node resolveIncludes(const YAML::Node& node, const fs::path& base_dir,
                           const std::string& source, const std::string& prefix,
                           std::map<std::string, std::string>& sources, int depth) {
  if (!node.IsMap()) return node;
  if (depth > 16) throw ConfigError("config error in " + source + ": includes nest deeper than 16");
  YAML::Node result(YAML::NodeType::Map);
  if (node["include"]) {
    if (!node["include"].IsScalar())
      throw ConfigError("config error in " + source + ": key '" + joinPath({prefix}, "include") +
                        "': expected a file path");
    fs::path inc = node["include"].as<std::string>();
    if (inc.is_relative()) inc = base_dir / inc;
    std::string text;
    try {
      text = readFile(inc);
    } catch (const InputError&) {
      throw ConfigError("config error in " + source + ": key '" + joinPath({prefix}, "include") +
                        "': cannot read included file " + inc.string());
    }
    YAML::Node included = parseText(text, inc.string());
    recordSources(included, prefix, inc.string(), sources);
    result = resolveIncludes(included, inc.parent_path(), inc.string(), prefix, sources, depth + 1);
  }
  for (const auto& kv : node) {
    const std::string key = keyText(kv.first, source, prefix);
    if (key == "include") continue;
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    recordSources(kv.second, path, source, sources);
    YAML::Node child = resolveIncludes(kv.second, base_dir, source, path, sources, depth + 1);
    result[key] = result[key] ? merge(result[key], child) : child;
  }
  return result;
}

void applyOverride(Config::State& state, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string origin = "--set " + assignment;
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("config error in " + origin + ": expected KEY=VALUE");
  const std::string dotted = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(dotted);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw ConfigError("config error in " + origin + ": empty key segment");
    parts.push_back(part);
  }
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("config error in " + origin + ": value is not valid YAML: " + e.what());
  }
  // Walk with explicit copies: yaml-cpp nodes are handles, so `node = node[k]` would overwrite.
  std::vector<YAML::Node> chain{state.tree};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap())
      throw ConfigError("config error in " + origin + ": key '" +
                        joinPath(std::vector<std::string>(
                            parts.begin(), parts.begin() + static_cast<long>(i) + 1)) +
                        "' is not a section");
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
      // A section the override creates comes from the override, not from the file.
      state.key_sources[joinPath(std::vector<std::string>(
          parts.begin(), parts.begin() + static_cast<long>(i) + 1))] = origin;
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
  recordSources(value, dotted, origin, state.key_sources);
}

std::shared_ptr<Config::State> makeState(const YAML::Node& raw, const std::string& source,
                                         const fs::path& base_dir,
                                         const std::vector<std::string>& overrides) {
  auto state = std::make_shared<Config::State>();
  state->default_source = source;
  state->tree = resolveIncludes(raw, base_dir, source, "", state->key_sources, 0);
  for (const auto& o : overrides) applyOverride(*state, o);
  return state;
}

void collectUnused(const YAML::Node& node, const std::string& prefix, const Config::State& state,
                   std::vector<std::string>& out) {
  for (const auto& kv : node) {
    const std::string key = keyText(kv.first, "", prefix);
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (!state.used.count(path)) {
      out.push_back(path);
    } else if (kv.second.IsMap()) {
      collectUnused(kv.second, path, state, out);
    }
  }
}

// Edit distance, for "did you mean" hints on misspelt keys.
size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string describeNode(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

}  // namespace

Config::Config(std::shared_ptr<State> state) : state_(std::move(state)) {}
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::~Config() = default;

Config Config::fromFile(const std::string& path, const std::vector<std::string>& overrides) {
  if (!fs::exists(path)) throw ConfigError("config file not found: " + path);
  std::string text;
  try {
    text = readFile(path);
  } catch (const InputError&) {
    throw ConfigError("config file cannot be read: " + path);
  }
  Config cfg(makeState(parseText(text, path), path, fs::path(path).parent_path(), overrides));
  cfg.state_->source_path = path;
  return cfg;
}

Config Config::fromString(const std::string& yaml, const std::string& source,
                          const std::vector<std::string>& overrides) {
  return Config(makeState(parseText(yaml, source), source, fs::current_path(), overrides));
}

Config Config::empty(const std::vector<std::string>& overrides) {
  return Config(
      makeState(YAML::Node(YAML::NodeType::Map), "<defaults>", fs::current_path(), overrides));
}

ConfigSection Config::root() const { return ConfigSection(state_, {}); }
const std::string& Config::sourcePath() const { return state_->source_path; }

void Config::checkAllKeysUsed() const {
  std::vector<std::string> unused;
  collectUnused(state_->tree, "", *state_, unused);
  if (unused.empty()) return;
  std::ostringstream msg;
  msg << "config error: unknown key" << (unused.size() > 1 ? "s" : "") << ":";
  for (const auto& path : unused) {
    msg << "\n  '" << path << "' (from " << state_->sourceOf(path) << ")";
    // Suggest the closest key the program did read at the same level.
    const auto dot = path.rfind('.');
    const std::string parent = dot == std::string::npos ? "" : path.substr(0, dot + 1);
    const std::string leaf = dot == std::string::npos ? path : path.substr(dot + 1);
    std::string best;
    size_t best_d = 3;
    for (const auto& used : state_->used) {
      if (used.compare(0, parent.size(), parent) != 0) continue;
      const std::string rest = used.substr(parent.size());
      if (rest.find('.') != std::string::npos) continue;
      const size_t d = editDistance(leaf, rest);
      if (d < best_d) {
        best_d = d;
        best = used;
      }
    }
    if (!best.empty()) msg << ", did you mean '" << best << "'?";
  }
  throw ConfigError(msg.str());
}

std::string Config::resolvedYaml(const std::string& section) const {
  YAML::Emitter out;
  out << (section.empty() ? state_->resolved : state_->resolved[section]);
  return std::string(out.c_str()) + "\n";
}

namespace {
void flattenInto(const YAML::Node& node, const std::string& path,
                 std::map<std::string, std::string>& leaves) {
  if (node.IsMap() && node.size() > 0) {
    for (const auto& kv : node) {
      const auto key = kv.first.as<std::string>();
      flattenInto(kv.second, path.empty() ? key : path + "." + key, leaves);
    }
    return;
  }
  if (node.IsScalar()) {
    leaves[path] = node.Scalar();
    return;
  }
  YAML::Emitter out;
  out << YAML::Flow << node;
  leaves[path] = node.IsNull() ? "" : out.c_str();
}
}  // namespace

std::map<std::string, std::string> Config::resolvedLeaves() const {
  std::map<std::string, std::string> leaves;
  flattenInto(state_->resolved, "", leaves);
  return leaves;
}

// ---------------------------------------------------------------------------------------------

namespace {
YAML::Node lookup(const YAML::Node& tree, const std::vector<std::string>& path) {
  std::vector<YAML::Node> chain{tree};
  for (const auto& p : path) {
    if (!chain.back().IsMap()) return YAML::Node();
    YAML::Node next = chain.back()[p];
    if (!next.IsDefined()) return YAML::Node();
    chain.push_back(next);
  }
  return chain.back();
}

YAML::Node resolvedSlot(YAML::Node& resolved, const std::vector<std::string>& path) {
  std::vector<YAML::Node> chain{resolved};
  for (const auto& p : path) {
    YAML::Node next = chain.back()[p];
    if (!next.IsDefined() || !next.IsMap()) {
      chain.back()[p] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[p];
    }
    chain.push_back(next);
  }
  return chain.back();
}

// Resolved values are written back as YAML; doubles with 15 significant digits so that 0.7
// reads back as 0.7 rather than 0.69999999999999996.
template <typename T>
YAML::Node encode(const T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", static_cast<double>(v));
    return YAML::Node(std::string(buf));
  } else {
    return YAML::Node(v);
  }
}

template <typename T>
bool convert(const YAML::Node& n, T& out) {
  if (!n.IsScalar()) return false;
  return YAML::convert<T>::decode(n, out);
}
}  // namespace

std::string ConfigSection::pathOf(const std::string& key) const { return joinPath(path_, key); }

void ConfigSection::fail(const std::string& key, const std::string& what) const {
  raise(*state_, pathOf(key), what);
}

bool ConfigSection::has(const std::string& key) const {
  YAML::Node here = lookup(state_->tree, path_);
  return here.IsMap() && here[key].IsDefined() && !here[key].IsNull();
}

std::vector<std::string> ConfigSection::keys() const {
  std::vector<std::string> out;
  YAML::Node here = lookup(state_->tree, path_);
  if (here.IsMap())
    for (const auto& kv : here) out.push_back(keyText(kv.first, "", joinPath(path_, "")));
  return out;
}

ConfigSection ConfigSection::section(const std::string& key) const {
  std::vector<std::string> child = path_;
  child.push_back(key);
  YAML::Node node = lookup(state_->tree, child);
  if (node.IsDefined() && !node.IsNull() && !node.IsMap())
    raise(*state_, pathOf(key), "expected a section (map), got " + describeNode(node));
  state_->used.insert(pathOf(key));
  resolvedSlot(state_->resolved, child);
  return ConfigSection(state_, child);
}

namespace {
// Shared body of every typed read: find, convert, check, record.
template <typename T, typename Check>
T readValue(const std::shared_ptr<Config::State>& state, const std::vector<std::string>& path,
            const std::string& key, const T* fallback, const char* type_name, Check check) {
  const std::string dotted = joinPath(path, key);
  YAML::Node here = lookup(state->tree, path);
  YAML::Node node = here.IsMap() ? here[key] : YAML::Node();
  T value{};
  if (!node.IsDefined() || node.IsNull()) {
    if (!fallback) raise(*state, dotted, "required key is missing");
    value = *fallback;
  } else {
    if (!convert(node, value))
      raise(*state, dotted, std::string("expected ") + type_name + ", got " + describeNode(node));
    check(dotted, value);
  }
  state->used.insert(dotted);
  resolvedSlot(state->resolved, path)[key] = encode(value);
  return value;
}

template <typename T>
std::vector<T> readList(const std::shared_ptr<Config::State>& state,
                        const std::vector<std::string>& path, const std::string& key,
                        const std::vector<T>& fallback, const char* type_name,
                        const std::function<void(const std::string&, const T&)>& check) {
  const std::string dotted = joinPath(path, key);
  YAML::Node here = lookup(state->tree, path);
  YAML::Node node = here.IsMap() ? here[key] : YAML::Node();
  std::vector<T> values;
  if (!node.IsDefined() || node.IsNull()) {
    values = fallback;
  } else {
    if (!node.IsSequence())
      raise(*state, dotted,
            std::string("expected a list of ") + type_name + ", got " + describeNode(node));
    for (size_t i = 0; i < node.size(); ++i) {
      T v{};
      if (!convert(node[i], v))
        raise(*state, dotted + "[" + std::to_string(i) + "]",
              std::string("expected ") + type_name + ", got " + describeNode(node[i]));
      check(dotted + "[" + std::to_string(i) + "]", v);
      values.push_back(v);
    }
  }
  state->used.insert(dotted);
  YAML::Node seq(YAML::NodeType::Sequence);
  for (const auto& v : values) seq.push_back(encode(v));
  resolvedSlot(state->resolved, path)[key] = seq;
  return values;
}
}  // namespace

#define SMARTWAY_BOUNDS_CHECK(bounds)                                                              \
  [&](const std::string& dotted, double v) {                                                       \
    if (!std::isfinite(v) || !(bounds).contains(v))                                                \
      raise(*state_, dotted, "value " + shortestNumber(v) + " is outside " + (bounds).describe()); \
  }

double ConfigSection::getDouble(const std::string& key, double fallback, Bounds bounds) const {
  return readValue<double>(state_, path_, key, &fallback, "a number",
                           SMARTWAY_BOUNDS_CHECK(bounds));
}
double ConfigSection::requireDouble(const std::string& key, Bounds bounds) const {
  return readValue<double>(state_, path_, key, nullptr, "a number", SMARTWAY_BOUNDS_CHECK(bounds));
}
int ConfigSection::getInt(const std::string& key, int fallback, Bounds bounds) const {
  return readValue<int>(state_, path_, key, &fallback, "an integer", SMARTWAY_BOUNDS_CHECK(bounds));
}
int ConfigSection::requireInt(const std::string& key, Bounds bounds) const {
  return readValue<int>(state_, path_, key, nullptr, "an integer", SMARTWAY_BOUNDS_CHECK(bounds));
}
bool ConfigSection::getBool(const std::string& key, bool fallback) const {
  return readValue<bool>(state_, path_, key, &fallback, "true or false", [](auto&, bool) {});
}
std::string ConfigSection::getString(const std::string& key, const std::string& fallback) const {
  return readValue<std::string>(state_, path_, key, &fallback, "a string", [](auto&, auto&) {});
}
std::string ConfigSection::requireString(const std::string& key) const {
  return readValue<std::string>(state_, path_, key, nullptr, "a string", [](auto&, auto&) {});
}
std::string ConfigSection::getChoice(const std::string& key, const std::string& fallback,
                                     const std::vector<std::string>& choices) const {
  return readValue<std::string>(state_, path_, key, &fallback, "a string",
                                [&](const std::string& dotted, const std::string& v) {
                                  if (std::find(choices.begin(), choices.end(), v) != choices.end())
                                    return;
                                  std::string list;
                                  for (const auto& c : choices)
                                    list += (list.empty() ? "" : ", ") + c;
                                  raise(*state_, dotted, "'" + v + "' is not one of: " + list);
                                });
}
std::vector<double> ConfigSection::getDoubles(const std::string& key,
                                              const std::vector<double>& fallback,
                                              Bounds bounds) const {
  return readList<double>(state_, path_, key, fallback, "numbers", SMARTWAY_BOUNDS_CHECK(bounds));
}
std::vector<int> ConfigSection::getInts(const std::string& key, const std::vector<int>& fallback,
                                        Bounds bounds) const {
  return readList<int>(state_, path_, key, fallback, "integers",
                       [&](const std::string& dotted, const int& v) {
                         SMARTWAY_BOUNDS_CHECK(bounds)(dotted, static_cast<double>(v));
                       });
}
std::vector<std::string> ConfigSection::getStrings(const std::string& key,
                                                   const std::vector<std::string>& fallback) const {
  return readList<std::string>(state_, path_, key, fallback, "strings", [](auto&, auto&) {});
}
#undef SMARTWAY_BOUNDS_CHECK

}  // namespace smartway::core
