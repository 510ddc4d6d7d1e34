#include "common/parse_number.h"

#include <charconv>
#include <system_error>

namespace focustune {

namespace {

// from_chars refuses a leading '+'; a '+' followed by another sign stays refused.
std::string_view without_plus(std::string_view t) {
  if (t.size() > 1 && t[0] == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
  return t;
}

template <class T>
Parsed<T> whole(std::string_view t) {
  Parsed<T> p;
  if (t.empty()) return p;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), p.value);
  if (ptr != t.data() + t.size()) return p;  // trailing text (or nothing read): a syntax error either way
  if (ec == std::errc::result_out_of_range) p.error = ParseError::Range;
  else if (ec == std::errc()) p.error = ParseError::None;
  return p;
}

}  // namespace

Parsed<uint64_t> parse_unsigned(std::string_view text) {
  if (text.empty() || text[0] < '0' || text[0] > '9') return {};
  return whole<uint64_t>(text);
}

Parsed<int64_t> parse_integer(std::string_view text) { return whole<int64_t>(without_plus(text)); }

Parsed<double> parse_real(std::string_view text) { return whole<double>(without_plus(text)); }

}  // namespace focustune
