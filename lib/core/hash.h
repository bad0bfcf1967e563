#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// FNV-1a (64 bit): a stable, platform-independent hash for ids and cache keys (not for security).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

namespace smartway::core {

class Fnv1a64 {
 public:
  Fnv1a64& add(const void* data, size_t bytes) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < bytes; ++i) state_ = (state_ ^ p[i]) * kPrime;
    return *this;
  }
  Fnv1a64& add(std::string_view text) { return add(text.data(), text.size()); }
  /// The same step over 8-byte words (the tail byte by byte): 8x faster for images and tensors,
  /// where a change is to be noticed, not a published value matched (ours: not FNV's vectors).
  Fnv1a64& addWords(const void* data, size_t bytes) {
    const auto* p = static_cast<const uint8_t*>(data);
    const size_t words = bytes / 8;
    for (size_t i = 0; i < words; ++i) {
      uint64_t w;
      std::memcpy(&w, p + 8 * i, 8);
      state_ = (state_ ^ w) * kPrime;
    }
    return add(p + 8 * words, bytes - 8 * words);
  }
  uint64_t value() const { return state_; }
  /// 16 lower-case hex digits.
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(state_));
    return buf;
  }

 private:
  static constexpr uint64_t kOffset = 14695981039346656037ull, kPrime = 1099511628211ull;
  uint64_t state_ = kOffset;
};

}  // namespace smartway::core
