#include "mllm/reply_parser.h"

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/json_text.h"

namespace smartway::mllm {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Drops markdown emphasis, quotes and brackets around a value.
std::string clean(std::string s) {
  s = trim(s);
  bool changed = true;
  while (changed && !s.empty()) {
    changed = false;
    for (const std::string wrap : {"**", "*", "`", "\"", "'"})
      if (s.size() >= 2 * wrap.size() && s.rfind(wrap, 0) == 0 &&
          s.compare(s.size() - wrap.size(), wrap.size(), wrap) == 0) {
        s = trim(s.substr(wrap.size(), s.size() - 2 * wrap.size()));
        changed = true;
      }
    while (!s.empty() && (s.front() == '*' || s.front() == '`')) {
      s.erase(0, 1);
      changed = true;
    }
    while (!s.empty() &&
           (s.back() == '*' || s.back() == '`' || s.back() == '.' || s.back() == '!')) {
      s.pop_back();
      changed = true;
    }
    s = trim(s);
  }
  return s;
}

struct Resolved {
  int option = -1;
  std::string how, error;
};

std::string letters(size_t n) {
  return n == 0 ? "none" : std::string("A-") + static_cast<char>('A' + n - 1);
}

// A letter (A, (A), "Option A", "A. turn left ...", "a)") or an option's text.
Resolved resolveAction(const std::string& raw, const std::vector<std::string>& options,
                       const std::string& how) {
  std::string v = clean(raw);
  std::string l = lower(v);
  for (const std::string prefix : {"option ", "choice ", "answer "})
    if (l.rfind(prefix, 0) == 0) {
      v = trim(v.substr(prefix.size()));
      l = lower(v);
    }
  if (!v.empty() && v.front() == '(' && v.size() >= 3 && v[2] == ')') {
    v = v.substr(1, 1) + v.substr(3);
    l = lower(v);
  }
  if (!v.empty() && std::isalpha(static_cast<unsigned char>(v[0])) &&
      (v.size() == 1 || std::string(".):,; -").find(v[1]) != std::string::npos)) {
    const int idx = std::toupper(static_cast<unsigned char>(v[0])) - 'A';
    if (idx < static_cast<int>(options.size())) return {idx, how, ""};
    // A lone letter past the options is an out-of-range choice, unless it reads as a word ("a").
    if (v.size() == 1 || v[1] != ' ')
      return {-1, how,
              "option " + std::string(1, static_cast<char>(std::toupper(v[0]))) +
                  " does not exist (the options are " + letters(options.size()) + ")"};
  }
  // The option's text instead of its letter: an exact match, else the one option it names.
  for (size_t i = 0; i < options.size(); ++i)
    if (lower(options[i]) == l) return {static_cast<int>(i), "option_text", ""};
  std::vector<int> hits;
  for (size_t i = 0; i < options.size(); ++i) {
    const std::string o = lower(options[i]);
    if (!l.empty() && (l.find(o) != std::string::npos || o.find(l) != std::string::npos))
      hits.push_back(static_cast<int>(i));
  }
  if (hits.size() == 1) return {hits[0], "option_text", ""};
  // Keywords for the two fixed options.
  auto findOption = [&](const std::string& word) {
    for (size_t i = 0; i < options.size(); ++i)
      if (lower(options[i]).find(word) != std::string::npos) return static_cast<int>(i);
    return -1;
  };
  if (l == "stop" || l.rfind("stop ", 0) == 0 || l.rfind("stop,", 0) == 0)
    return {findOption("stop"), "option_text", ""};
  if (l.find("move back") != std::string::npos || l.find("backtrack") != std::string::npos) {
    const int i = findOption("move back to last");
    if (i >= 0) return {i, "option_text", ""};
  }
  return {-1, how,
          "the action \"" + v.substr(0, 80) + "\" names no option (answer with one letter of " +
              letters(options.size()) + ")"};
}

std::optional<nlohmann::json> findJson(const std::string& text) {
  auto tryParse = [](const std::string& s) -> std::optional<nlohmann::json> {
    // A lone surrogate escape would make nlohmann refuse the whole reply.
    const auto j = nlohmann::json::parse(core::withLoneSurrogatesReplaced(s), nullptr, false);
    if (!j.is_discarded() && j.is_object()) return j;
    return std::nullopt;
  };
  if (auto j = tryParse(trim(text))) return j;
  const size_t fence = text.find("```");
  if (fence != std::string::npos) {
    size_t start = text.find('\n', fence);
    const size_t end = start == std::string::npos ? std::string::npos : text.find("```", start);
    if (end != std::string::npos)
      if (auto j = tryParse(text.substr(start + 1, end - start - 1))) return j;
  }
  // The first balanced {...} inside prose.
  for (size_t open = text.find('{'); open != std::string::npos; open = text.find('{', open + 1)) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (size_t i = open; i < text.size(); ++i) {
      const char ch = text[i];
      if (in_string) {
        if (escaped)
          escaped = false;
        else if (ch == '\\')
          escaped = true;
        else if (ch == '"')
          in_string = false;
      } else if (ch == '"') {
        in_string = true;
      } else if (ch == '{') {
        ++depth;
      } else if (ch == '}' && --depth == 0) {
        if (auto j = tryParse(text.substr(open, i - open + 1))) return j;
        break;
      }
    }
  }
  return std::nullopt;
}

// Keys compared without case, spaces or underscores ("New Planning" == "new_planning").
std::string keyOf(const std::string& k) {
  std::string out;
  for (char ch : k)
    if (std::isalnum(static_cast<unsigned char>(ch)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

std::string stringOf(const nlohmann::json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// The text of a "Label:" section: from after the label to the next known label or the end.
std::optional<std::string> section(const std::string& text, const std::string& label) {
  const std::string l = lower(text);
  size_t best = std::string::npos;
  for (size_t pos = l.find(label); pos != std::string::npos; pos = l.find(label, pos + 1)) {
    const bool at_line_start = pos == 0 || l[pos - 1] == '\n' || l[pos - 1] == '*' ||
                               l[pos - 1] == '#' || l[pos - 1] == ' ';
    size_t after = pos + label.size();
    while (after < l.size() && (l[after] == '*' || l[after] == ' ')) ++after;
    if (at_line_start && after < l.size() && l[after] == ':')
      best = after + 1;  // the last one wins
  }
  if (best == std::string::npos) return std::nullopt;
  size_t end = text.size();
  for (const std::string next : {"\nthought", "\nnew planning", "\naction", "\n**thought",
                                 "\n**new planning", "\n**action"}) {
    const size_t p = l.find(next, best);
    if (p != std::string::npos) end = std::min(end, p);
  }
  return trim(text.substr(best, end - best));
}

}  // namespace

ParsedReply parseReply(const std::string& reply, const std::vector<std::string>& options) {
  ParsedReply r;
  if (trim(reply).empty()) {
    r.error = "the reply was empty";
    return r;
  }
  if (const auto j = findJson(reply)) {
    std::optional<std::string> action;
    for (const auto& [k, v] : j->items()) {
      const std::string key = keyOf(k);
      if (key == "action" || key == "answer" || key == "choice")
        action = stringOf(v);
      else if (key == "thought" || key == "thoughts" || key == "reasoning")
        r.thought = stringOf(v);
      else if (key == "newplanning" || key == "planning" || key == "plan")
        r.plan = stringOf(v);
    }
    if (action) {
      const auto res = resolveAction(*action, options, "json");
      r.option = res.option;
      r.how = res.how;
      r.error = res.error;
      r.ok = res.option >= 0;
      return r;
    }
  }
  if (auto t = section(reply, "thought")) r.thought = *t;
  if (auto p = section(reply, "new planning")) r.plan = *p;
  if (auto a = section(reply, "action")) {
    // The first line of the section holds the choice; prose may follow.
    const std::string first = trim(a->substr(0, a->find('\n')));
    const auto res = resolveAction(first, options, "action_line");
    r.option = res.option;
    r.how = res.how;
    r.error = res.error;
    r.ok = res.option >= 0;
    return r;
  }
  // No Action line: the last "(X)" that names an option.
  for (size_t pos = reply.rfind('('); pos != std::string::npos && pos + 2 < reply.size();
       pos = pos ? reply.rfind('(', pos - 1) : std::string::npos) {
    if (std::isalpha(static_cast<unsigned char>(reply[pos + 1])) && reply[pos + 2] == ')') {
      const int idx = std::toupper(static_cast<unsigned char>(reply[pos + 1])) - 'A';
      if (idx >= 0 && idx < static_cast<int>(options.size())) {
        r.option = idx;
        r.how = "parenthesised";
        r.ok = true;
        return r;
      }
    }
    if (pos == 0) break;
  }
  // A bare letter or option text as the whole reply.
  const auto res = resolveAction(reply, options, "option_text");
  if (res.option >= 0) {
    r.option = res.option;
    r.how = res.how;
    r.ok = true;
    return r;
  }
  r.error =
      "no action found: end the reply with \"Action: <letter>\" or answer in JSON with an "
      "\"action\" key";
  return r;
}

}  // namespace smartway::mllm
