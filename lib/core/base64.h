#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Base64 (RFC 4648, with padding): images as data URLs for the LLM client and the HTML report.
#include <cstddef>
#include <cstdint>
#include <string>

namespace smartway::core {

std::string base64Encode(const uint8_t* data, size_t size);
inline std::string base64Encode(const std::string& bytes) {
  return base64Encode(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace smartway::core
