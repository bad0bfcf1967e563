#include "mllm/python_repr.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/errors.h"

namespace smartway::mllm {

namespace {
// The code point of the UTF-8 sequence at s[i] and its length; a byte that starts no valid
// sequence is taken alone (the JSON parser and our templates only hand over valid UTF-8).
std::pair<uint32_t, size_t> decodeUtf8(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
  if (len <= 1 || i + len > s.size()) return {c, 1};
  uint32_t cp = c & (0x7f >> len);
  for (size_t k = 1; k < len; ++k) {
    if ((b(k) & 0xc0) != 0x80) return {c, 1};
    cp = (cp << 6) | (b(k) & 0x3f);
  }
  return {cp, len};
}

// Non-ASCII code points str.isprintable() rejects, in the categories a model's text carries:
// Cc (C1), Zs other than ' ', Zl, Zp, the common Cf (with the unassigned U+2065 among them) and
// Co (the BMP's private-use area).
bool pythonNonPrintable(uint32_t cp) {
  constexpr std::pair<uint32_t, uint32_t> kRanges[] = {
      {0x80, 0xa0},     {0xad, 0xad},     {0x61c, 0x61c},   {0x1680, 0x1680},
      {0x180e, 0x180e}, {0x2000, 0x200f}, {0x2028, 0x202f}, {0x205f, 0x206f},
      {0x3000, 0x3000}, {0xe000, 0xf8ff}, {0xfeff, 0xfeff}, {0xfff9, 0xfffb}};
  for (const auto& [lo, hi] : kRanges)
    if (cp >= lo && cp <= hi) return true;
  return false;
}
}  // namespace

std::string pythonRepr(const std::string& s) {
  // CPython's unicode_repr: single quotes unless the text holds ' and no ".
  const bool has_single = s.find('\'') != std::string::npos,
             has_double = s.find('"') != std::string::npos;
  const char quote = has_single && !has_double ? '"' : '\'';
  std::string out(1, quote);
  for (size_t i = 0; i < s.size();) {
    const auto [cp, len] = decodeUtf8(s, i);
    const char ch = s[i];
    if (ch == quote || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\t') {
      out += "\\t";
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (cp < 0x20 || cp == 0x7f || (len > 1 && pythonNonPrintable(cp))) {
      char buf[12];
      std::snprintf(buf, sizeof buf, cp < 0x100 ? "\\x%02x" : "\\u%04x", static_cast<unsigned>(cp));
      out += buf;
    } else {
      out.append(s, i, len);
    }
    i += len;
  }
  return out + quote;
}

namespace {
// repr(float): the shortest digits that round-trip, fixed notation for decimal exponents
// -4 < e <= 16 (with ".0" when whole), else d.ddde+XX (CPython's float_repr_style 'short').
std::string pythonFloatRepr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string sci(buf, r.ptr);  // [-]d[.ddd]e(+|-)XX
  std::string sign;
  if (sci[0] == '-') {
    sign = "-";
    sci.erase(0, 1);
  }
  const size_t e = sci.find('e');
  std::string digits = sci.substr(0, e);
  digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
  const int decpt = std::stoi(sci.substr(e + 1)) + 1;  // x = 0.digits * 10^decpt
  if (decpt <= -4 || decpt > 16) {
    std::string m = digits.substr(0, 1);
    if (digits.size() > 1) m += "." + digits.substr(1);
    const int exp = decpt - 1;
    char eb[16];
    std::snprintf(eb, sizeof eb, "e%c%02d", exp < 0 ? '-' : '+', std::abs(exp));
    return sign + m + eb;
  }
  std::string out;
  if (decpt <= 0) {
    out = "0." + std::string(static_cast<size_t>(-decpt), '0') + digits;
  } else if (static_cast<size_t>(decpt) >= digits.size()) {
    out = digits + std::string(static_cast<size_t>(decpt) - digits.size(), '0') + ".0";
  } else {
    out = digits.substr(0, static_cast<size_t>(decpt)) + "." +
          digits.substr(static_cast<size_t>(decpt));
  }
  return sign + out;
}

std::string pythonReprOfJson(const nlohmann::ordered_json& v) {
  switch (v.type()) {
    case nlohmann::ordered_json::value_t::null: return "None";
    case nlohmann::ordered_json::value_t::boolean: return v.get<bool>() ? "True" : "False";
    case nlohmann::ordered_json::value_t::number_integer: return std::to_string(v.get<int64_t>());
    case nlohmann::ordered_json::value_t::number_unsigned: return std::to_string(v.get<uint64_t>());
    case nlohmann::ordered_json::value_t::number_float: return pythonFloatRepr(v.get<double>());
    case nlohmann::ordered_json::value_t::string: return pythonRepr(v.get<std::string>());
    case nlohmann::ordered_json::value_t::array: {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + pythonReprOfJson(v[i]);
      return out + "]";
    }
    case nlohmann::ordered_json::value_t::object: {
      std::string out = "{";
      bool first = true;
      for (const auto& [key, item] : v.items()) {
        out += (first ? "" : ", ") + pythonRepr(key) + ": " + pythonReprOfJson(item);
        first = false;
      }
      return out + "}";
    }
    default: return v.dump();  // binary and discarded values never come out of a parse
  }
}

}  // namespace

std::string pythonStr(const nlohmann::ordered_json& value) {
  return value.is_string() ? value.get<std::string>() : pythonReprOfJson(value);
}

std::string pythonStrOfJson(const std::string& json_text) {
  try {
    return pythonStr(nlohmann::ordered_json::parse(json_text));
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(std::string("not JSON: ") + e.what());
  }
}

std::string pythonListRepr(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + pythonRepr(items[i]);
  return out + "]";
}

}  // namespace smartway::mllm
