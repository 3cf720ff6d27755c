#pragma once
// printf-style formatting into a std::string. GCC 12 (Debian 12) has no <format>; this keeps the
// fixed-precision numbers of CSV rows, titles and log lines in one place, and never truncates.

#include <cstdio>
#include <string>

namespace srq {

/// `format` (a printf format) applied to `args`, as a string of exactly the printed length.
template <typename... Args>
std::string formatted(const char* format, Args... args) {
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-vararg): printf is the point here
  const int n = std::snprintf(nullptr, 0, format, args...);
  if (n <= 0) {
    return {};
  }
  std::string out(static_cast<std::size_t>(n), '\0');
  // Writes n characters and the terminator, which std::string already holds at out[n].
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

}  // namespace srq
