#include "core/json_text.h"

namespace smartway::core {

namespace {
// The value of the "\\uXXXX" escape at `at` (its backslash), or -1 where none is.
int unicodeEscapeAt(std::string_view text, size_t at) {
  if (at + 6 > text.size() || text[at] != '\\' || text[at + 1] != 'u') return -1;
  int value = 0;
  for (size_t k = at + 2; k < at + 6; ++k) {
    const char c = text[k];
    const int digit = c >= '0' && c <= '9'   ? c - '0'
                      : c >= 'a' && c <= 'f' ? c - 'a' + 10
                      : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                             : -1;
    if (digit < 0) return -1;
    value = value * 16 + digit;
  }
  return value;
}
}  // namespace

std::string withLoneSurrogatesReplaced(std::string_view json_text) {
  if (json_text.find("\\u") == std::string_view::npos) return std::string(json_text);
  std::string out;
  out.reserve(json_text.size());
  bool in_string = false;
  size_t i = 0;
  while (i < json_text.size()) {
    const char c = json_text[i];
    if (!in_string || c != '\\') {
      in_string = in_string != (c == '"');
      out += c;
      ++i;
      continue;
    }
    const int unit = unicodeEscapeAt(json_text, i);
    if (unit < 0xD800 || unit > 0xDFFF) {  // another escape (or a malformed one), kept
      out.append(json_text.substr(i, 2));
      i += 2;
      continue;
    }
    const int next = unicodeEscapeAt(json_text, i + 6);
    if (unit <= 0xDBFF && next >= 0xDC00 && next <= 0xDFFF) {  // a pair
      out.append(json_text.substr(i, 12));
      i += 12;
      continue;
    }
    out += "\\ufffd";
    i += 6;
  }
  return out;
}

}  // namespace smartway::core
