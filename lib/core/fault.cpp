#include "core/fault.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>

namespace smartway::core {
namespace {
struct KillSpec {
  std::string point;  // empty: no kill requested
  long nth = 1;
  std::atomic<long> passes{0};
};

KillSpec& spec() {
  static KillSpec* s = [] {
    auto* k = new KillSpec;  // never destroyed: killPoint may run during static destruction
    if (const char* env = std::getenv("SMARTWAY_KILL_AT"); env && *env) {
      const std::string v(env);
      const auto at = v.rfind('@');
      k->point = v.substr(0, at);
      if (at != std::string::npos)
        k->nth = std::max(1L, std::strtol(v.c_str() + at + 1, nullptr, 10));
    }
    return k;
  }();
  return *s;
}
}  // namespace

void killPoint(std::string_view point) {
  KillSpec& s = spec();
  if (s.point.empty()) return;
  const std::string_view want(s.point);
  const bool match = want.back() == '*'
                         ? point.substr(0, want.size() - 1) == want.substr(0, want.size() - 1)
                         : point == want;
  if (!match) return;
  if (s.passes.fetch_add(1) + 1 == s.nth) ::kill(::getpid(), SIGKILL);
}

}  // namespace smartway::core
