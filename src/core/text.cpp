#include "src/core/text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace tangle {

std::string format(const char* pattern, ...) {
  va_list args;
  va_start(args, pattern);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, pattern, args);
  va_end(args);
  std::vector<char> buf(n > 0 ? static_cast<std::size_t>(n) + 1 : 1, '\0');
  std::vsnprintf(buf.data(), buf.size(), pattern, again);
  va_end(again);
  return buf.data();
}

std::string number_text(double value, int digits) { return format("%.*g", digits, value); }

/// Significant digits of the shortest scientific form that reads back as v (std::to_chars): no
/// form has fewer, though printf's correctly rounded form of that length may need one more next
/// to a power of two, where the gaps between doubles differ on either side.
int shortest_digits(double v) {
  char text[64];
  const char* end = std::to_chars(text, text + sizeof text, v, std::chars_format::scientific).ptr;
  int digits = 0;
  for (const char* c = text; c != end && *c != 'e'; ++c) digits += std::isdigit(static_cast<unsigned char>(*c)) != 0;
  return std::max(digits, 1);
}

int round_trip_digits(double v) {
  int digits = shortest_digits(v);
  for (; digits < 17; ++digits)
    if (std::strtod(format("%.*e", digits - 1, v).c_str(), nullptr) == v) break;
  return digits;
}

std::string round_trip_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return format("%.0f", v);  // integers in full: "60", not "6e+01"
  return format("%.*g", round_trip_digits(v), v);
}

std::string shortened(const std::string& text, std::size_t n) {
  return text.size() <= n ? text : text.substr(0, n > 3 ? n - 3 : 0) + "...";
}

}  // namespace tangle
