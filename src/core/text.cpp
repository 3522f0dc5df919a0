#include "src/core/text.hpp"

#include <cstdarg>
#include <cstdio>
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

std::string shortened(const std::string& text, std::size_t n) {
  return text.size() <= n ? text : text.substr(0, n > 3 ? n - 3 : 0) + "...";
}

}  // namespace tangle
