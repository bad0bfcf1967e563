#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// JSON as text, before a parser reads it. No JSON library in this header.
#include <string>
#include <string_view>

namespace smartway::core {

/// `json_text` with every lone UTF-16 surrogate escape inside a string (`\uD800`-`\uDBFF` not
/// followed by a low one, or `\uDC00`-`\uDFFF` after no high one) written `\ufffd`; everything
/// else as it is, malformed text included. Python's json.loads keeps such a surrogate in its str;
/// nlohmann refuses the whole text, and UTF-8 cannot hold the surrogate. So a text json.loads
/// reads becomes one nlohmann reads, with U+FFFD in the surrogate's place (ours). A high escape
/// and the low escape right after it stay a pair, as json.loads combines them.
std::string withLoneSurrogatesReplaced(std::string_view json_text);

}  // namespace smartway::core
