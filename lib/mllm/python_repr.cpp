#include "mllm/python_repr.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/json_text.h"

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

#include "mllm/python_nonprintable.inc"

// str.isprintable() of a non-ASCII code point, false where repr() escapes it.
bool pythonNonPrintable(uint32_t cp) {
  const auto after = std::upper_bound(
      std::begin(kReprEscapedRanges), std::end(kReprEscapedRanges), cp,
      [](uint32_t c, const std::pair<uint32_t, uint32_t>& range) { return c < range.first; });
  return after != std::begin(kReprEscapedRanges) && cp <= std::prev(after)->second;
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
      std::snprintf(buf, sizeof buf,
                    cp < 0x100     ? "\\x%02x"
                    : cp < 0x10000 ? "\\u%04x"
                                   : "\\U%08x",
                    static_cast<unsigned>(cp));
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
    case nlohmann::ordered_json::value_t::binary: {  // an int beyond 64 bits: its digits
      const auto& digits = v.get_binary();
      return std::string(digits.begin(), digits.end());
    }
    default: return v.dump();  // discarded values never come out of pythonJsonLoads
  }
}

// pythonJsonLoads, stage 1: every number token outside strings (NaN, Infinity and -Infinity
// among them) becomes "0 " in the text nlohmann parses, and its Python value is queued in
// document order: json.loads makes ints of any size and floats by float(), which gives inf on
// overflow where nlohmann refuses the number. A malformed token is left as it is, to fail the
// parse; the space keeps what follows a stand-in from joining it ("1.5.5" must not read as "0.0").
constexpr const char* kNumberStandIn = "0 ";
struct NumberTokens {
  std::string text;
  std::vector<nlohmann::ordered_json> values;
};

nlohmann::ordered_json pythonNumber(const std::string& token, bool is_integer) {
  if (!is_integer) return std::strtod(token.c_str(), nullptr);  // C locale: never set here
  const bool negative = token[0] == '-';
  const char* first = token.data() + (negative ? 1 : 0);
  const char* last = token.data() + token.size();
  uint64_t magnitude = 0;
  if (std::from_chars(first, last, magnitude).ec == std::errc{}) {
    if (!negative) return magnitude;
    if (magnitude <= uint64_t{1} << 63) return static_cast<int64_t>(0 - magnitude);
  }
  return nlohmann::ordered_json::binary(std::vector<uint8_t>(token.begin(), token.end()));
}

NumberTokens queueNumbers(const std::string& in) {
  NumberTokens out;
  const size_t n = in.size();
  const auto isDigit = [&](size_t i) { return i < n && in[i] >= '0' && in[i] <= '9'; };
  const auto digits = [&](size_t i) {  // the end of the digit run at i
    while (isDigit(i)) ++i;
    return i;
  };
  size_t i = 0;
  const auto constant = [&](const char* word, double value) {  // json's NaN, Infinity, -Infinity
    const size_t len = std::char_traits<char>::length(word);
    if (in.compare(i, len, word) != 0) return false;
    out.text += kNumberStandIn;
    out.values.emplace_back(value);
    i += len;
    return true;
  };
  while (i < n) {
    const char c = in[i];
    if (c == '"') {  // a string, copied as it is
      size_t j = i + 1;
      while (j < n && in[j] != '"') j += in[j] == '\\' ? 2 : 1;
      j = std::min(j + 1, n);
      out.text.append(in, i, j - i);
      i = j;
      continue;
    }
    if (constant("NaN", std::nan("")) || constant("Infinity", HUGE_VAL) ||
        constant("-Infinity", -HUGE_VAL))
      continue;
    // json's NUMBER_RE: (-?(?:0|[1-9]\d*))(\.\d+)?([eE][-+]?\d+)?
    size_t j = i + (c == '-' ? 1 : 0);
    if (!isDigit(j)) {
      // A '-' that starts no number would make one of the "0" that follows ("-NaN").
      if (c == '-') throw core::InputError("not JSON: a '-' that starts no number");
      out.text += c;
      ++i;
      continue;
    }
    j = in[j] == '0' ? j + 1 : digits(j);
    bool is_integer = true;
    if (j + 1 < n && in[j] == '.' && isDigit(j + 1)) {
      j = digits(j + 1);
      is_integer = false;
    }
    if (j < n && (in[j] == 'e' || in[j] == 'E')) {
      const size_t k = j + 1 + (j + 1 < n && (in[j + 1] == '+' || in[j + 1] == '-') ? 1 : 0);
      if (isDigit(k)) {
        j = digits(k);
        is_integer = false;
      }
    }
    out.values.push_back(pythonNumber(in.substr(i, j - i), is_integer));
    out.text += kNumberStandIn;
    i = j;
  }
  return out;
}

// Stage 2: nlohmann's SAX parser reads the rewritten text (strict JSON otherwise, as json.loads
// is: the same grammar, escapes and control-character rule) and this builds the value, each
// number from the queue. A repeated key keeps its first place and takes the last value, as a
// dict does.
class PythonValueBuilder {
 public:
  using Json = nlohmann::ordered_json;
  explicit PythonValueBuilder(std::vector<Json> numbers) : numbers_(std::move(numbers)) {}

  bool null() { return put(nullptr); }
  bool boolean(bool b) { return put(b); }
  bool number_integer(Json::number_integer_t) { return putNumber(); }
  bool number_unsigned(Json::number_unsigned_t) { return putNumber(); }
  bool number_float(Json::number_float_t, const std::string&) { return putNumber(); }
  bool string(std::string& s) { return put(std::move(s)); }
  bool binary(Json::binary_t&) { return false; }
  bool start_object(size_t) { return open(Json::object()); }
  bool key(std::string& k) {
    key_ = std::move(k);
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(size_t) { return open(Json::array()); }
  bool end_array() { return close(); }
  bool parse_error(size_t, const std::string&, const nlohmann::json::exception& e) {
    error_ = e.what();
    return false;
  }

  Json& root() { return root_; }
  const std::string& error() const { return error_; }

 private:
  // Python's C scanner recurses once per level and raises RecursionError near
  // sys.getrecursionlimit() (1000, less the caller's frames); ours: at most 900 levels.
  static constexpr size_t kMaxDepth = 900;

  Json* place(Json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Json& parent = *open_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    Json& slot = parent[key_];
    slot = std::move(value);
    return &slot;
  }
  bool put(Json value) {
    place(std::move(value));
    return true;
  }
  bool putNumber() {
    if (next_number_ >= numbers_.size()) return fail("a number the tokenizer did not see");
    return put(std::move(numbers_[next_number_++]));
  }
  bool open(Json container) {
    if (open_.size() == kMaxDepth) return fail("nested deeper than Python's json.loads reads");
    open_.push_back(place(std::move(container)));
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }
  bool fail(const char* why) {
    error_ = why;
    return false;
  }

  std::vector<Json> numbers_;
  size_t next_number_ = 0;
  Json root_;
  std::vector<Json*> open_;
  std::string key_;
  std::string error_;
};

}  // namespace

nlohmann::ordered_json pythonJsonLoads(const std::string& text) {
  // json.loads refuses a leading BOM ("Unexpected UTF-8 BOM"); nlohmann would skip it.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) throw core::InputError("not JSON: a leading UTF-8 BOM");
  // json.loads refuses a NUL anywhere (a control character); nlohmann would end the text there.
  if (text.find('\0') != std::string::npos) throw core::InputError("not JSON: a NUL byte");
  NumberTokens tokens = queueNumbers(core::withLoneSurrogatesReplaced(text));
  PythonValueBuilder builder(std::move(tokens.values));
  if (!nlohmann::ordered_json::sax_parse(tokens.text, &builder))
    throw core::InputError("not JSON: " + builder.error());
  return std::move(builder.root());
}

std::string pythonStr(const nlohmann::ordered_json& value) {
  return value.is_string() ? value.get<std::string>() : pythonReprOfJson(value);
}

const char* pythonReprUnicodeVersion() { return kReprUnicodeVersion; }

std::string pythonStrOfJson(const std::string& json_text) {
  return pythonStr(pythonJsonLoads(json_text));
}

std::string pythonListRepr(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + pythonRepr(items[i]);
  return out + "]";
}

}  // namespace smartway::mllm
