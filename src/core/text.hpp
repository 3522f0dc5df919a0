#pragma once
// Numbers and text in messages, logs and tables: one formatting for the whole code base.
#include <string>

namespace tangle {

/// printf-style formatting to a string.
std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

/// A number for a message: %g with `digits` significant digits ("1e+308", "0.05", "inf").
std::string number_text(double value, int digits = 6);

/// The text cut to at most n characters, ending in "..." when cut (keys and values echoed in messages).
std::string shortened(const std::string& text, std::size_t n);

}  // namespace tangle
