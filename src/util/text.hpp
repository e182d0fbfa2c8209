#pragma once
/// \file text.hpp
/// Internal text helpers shared by the library's messages and readers (one copy of each).
/// Not installed, not public API.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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

/// The Levenshtein distance between `a` and `b` (insertions, deletions, substitutions).
inline std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// The candidate closest to `word` for a "did you mean" (the first of the nearest), or "" when
/// none is close: an edit distance, ignoring case, of one in words of up to 4 characters and two
/// in longer ones. Words of over 200 characters are never close (bounded work).
template <class Names>
std::string closestName(std::string_view word, const Names& candidates) {
  if (word.size() > 200) return {};
  const std::string low = lower(word);
  std::string best;
  std::size_t bestDistance = 0;
  for (const auto& c : candidates) {
    const std::string_view cand(c);
    const std::size_t allowed = std::min(word.size(), cand.size()) <= 4 ? 1 : 2;
    const std::size_t d = editDistance(low, lower(cand));
    if (d <= allowed && (best.empty() || d < bestDistance)) {
      bestDistance = d;
      best = std::string(cand);
    }
  }
  return best;
}

/// "; did you mean 'x'?" for the closest of `candidates` (closestName), or "".
template <class Names>
std::string didYouMean(std::string_view word, const Names& candidates) {
  const std::string best = closestName(word, candidates);
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

}  // namespace ommpc::detail
