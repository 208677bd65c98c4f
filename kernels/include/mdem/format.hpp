// Numbers as text, for messages and names: printf-style formatting into a std::string, and the
// shortest decimal text that reads back to the same double. The one place the project formats.
#pragma once

#include <charconv>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace mdem {

/// printf-style formatting (any length): format("disc %lld at x = %.5f m", id, x).
[[gnu::format(printf, 1, 2)]] inline std::string format(const char* f, ...) {
  std::va_list args, again;
  va_start(args, f);
  va_copy(again, args);
  char buf[256];
  const int n = std::vsnprintf(buf, sizeof buf, f, args);
  va_end(args);
  std::string s;
  if (n >= 0 && static_cast<std::size_t>(n) < sizeof buf) {
    s.assign(buf, static_cast<std::size_t>(n));
  } else if (n >= 0) {
    s.resize(static_cast<std::size_t>(n));
    std::vsnprintf(s.data(), s.size() + 1, f, again);
  }
  va_end(again);
  return s;
}

/// The shortest decimal text that reads back to exactly v (std::to_chars: "1e-05", "0.49", "nan",
/// "-inf").
inline std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace mdem
