#pragma once
// Numbers and text in messages, logs and tables: one formatting for the whole code base.
#include <string>

namespace tangle {

/// printf-style formatting to a string.
std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

/// A number for a message: %g with `digits` significant digits ("1e+308", "0.05", "inf").
std::string number_text(double value, int digits = 6);

/// The fewest significant digits (1 to 17) with which a finite v, printed with %.*e or %.*g,
/// reads back as exactly v.
int round_trip_digits(double v);

/// A finite v in %g form with round_trip_digits(v) digits, an integer below 1e15 in full: the
/// shortest text that reads back as exactly v ("0.1", "1e-07", "12.27", "60").
std::string round_trip_text(double v);

/// The text cut to at most n characters, ending in "..." when cut (keys and values echoed in messages).
std::string shortened(const std::string& text, std::size_t n);
/// How much of a key or value a message echoes.
constexpr std::size_t kEchoedLength = 120;

}  // namespace tangle
