#pragma once
/// \file text.hpp
/// Internal text helpers shared by the library's messages and readers (one copy of each).
/// Not installed, not public API.
#include <cctype>
#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

namespace ommpc::detail {

/// A number for a message: printf's %.<digits>g (6 digits: what `std::ostream << x` writes).
inline std::string formatNumber(double x, int digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

/// A number with a fixed count of decimals for a table: printf's %.<decimals>f.
inline std::string formatFixed(double x, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

/// `s` without leading and trailing white space (std::isspace).
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// `s` in ASCII lower case.
inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// The whole of `s` as a number (an optional '+', then std::from_chars: locale-independent, no
/// white space); false when it is not one.
inline bool parseNumber(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace ommpc::detail
