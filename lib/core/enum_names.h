#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// The one table of names of an enum: each enum that a config, a file or a log spells declares
//   inline constexpr core::EnumName<Fusion> kFusionNames[] = {{Fusion::kMasked, "masked"}, ...};
// beside itself, and every read (ConfigSection::getEnum), write (enumName) and parse
// (enumFromName) goes through it, so a name is spelled once and no string compare of a kind
// remains anywhere else.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace smartway::core {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// `value`'s name; "?" for a value the table lacks (a table is complete by construction).
template <typename E, std::size_t N>
const char* enumName(const EnumName<E> (&table)[N], E value) {
  for (const auto& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// The value named `name`, or nothing.
template <typename E, std::size_t N>
std::optional<E> enumFromName(const EnumName<E> (&table)[N], std::string_view name) {
  for (const auto& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// Every name, in table order (a config's choices, a message's list).
template <typename E, std::size_t N>
std::vector<std::string> enumNames(const EnumName<E> (&table)[N]) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.name);
  return names;
}

}  // namespace smartway::core
