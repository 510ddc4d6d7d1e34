#pragma once
// Numbers read from text that must be the whole text: one strict parse for every reader (file
// fields, map metadata, checkpoints, part maps, command-line settings). The C library's readers
// each let something through that would make a file misread: std::stoul takes "-1" (wrapping to
// 2^64 - 1) and "12abc", strtod skips leading blanks and reads hex floats.
#include <cstdint>
#include <string_view>

namespace focustune {

enum class ParseError { None, Syntax, Range };

template <class T>
struct Parsed {
  T value{};
  ParseError error = ParseError::Syntax;
  explicit operator bool() const { return error == ParseError::None; }
};

// Decimal digits only: no sign, no blanks. Range: beyond 2^64 - 1.
Parsed<uint64_t> parse_unsigned(std::string_view text);
// An optional sign ('+' too, which C's printf may write), then decimal digits.
Parsed<int64_t> parse_integer(std::string_view text);
// An optional sign, then a decimal or scientific number, "inf" or "nan" (callers that need a
// finite value check for it, so they can say so). Range: beyond double's range, or so close to
// zero that it would read as 0 (subnormals are read).
Parsed<double> parse_real(std::string_view text);

}  // namespace focustune
