#include "src/core/text.hpp"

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

int round_trip_digits(double v) {
  int digits = 1;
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
