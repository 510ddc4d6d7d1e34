// The one strict number parse every reader uses (common/parse_number.h), by hand-picked cases:
// what the C library would have let through is refused, and range errors are told apart from
// syntax errors so a reader can say which.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/parse_number.h"

namespace focustune {
namespace {

TEST(ParseNumber, UnsignedTakesDecimalDigitsOnly) {
  EXPECT_EQ(parse_unsigned("0").value, 0u);
  EXPECT_EQ(parse_unsigned("42").value, 42u);
  EXPECT_EQ(parse_unsigned("0042").value, 42u);
  EXPECT_EQ(parse_unsigned("18446744073709551615").value, std::numeric_limits<uint64_t>::max());
  EXPECT_TRUE(parse_unsigned("18446744073709551615"));
  // std::stoul reads each of these as a number: a sign (wrapping), blanks, trailing text.
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "12abc", "1.0", "1e3", "0x10", "\t7"}) {
    const Parsed<uint64_t> p = parse_unsigned(bad);
    EXPECT_FALSE(p) << "'" << bad << "'";
    EXPECT_EQ(p.error, ParseError::Syntax) << "'" << bad << "'";
  }
  EXPECT_EQ(parse_unsigned("18446744073709551616").error, ParseError::Range);
  EXPECT_EQ(parse_unsigned("99999999999999999999999").error, ParseError::Range);
}

TEST(ParseNumber, IntegerTakesOneSign) {
  EXPECT_EQ(parse_integer("-5").value, -5);
  EXPECT_EQ(parse_integer("+5").value, 5);  // C's printf("%+d") writes it
  EXPECT_TRUE(parse_integer("+5"));
  EXPECT_EQ(parse_integer("-9223372036854775808").value, std::numeric_limits<int64_t>::min());
  for (const char* bad : {"", "+", "-", "+-5", "++5", "--5", " 5", "5 ", "5.0", "five"})
    EXPECT_EQ(parse_integer(bad).error, ParseError::Syntax) << "'" << bad << "'";
  EXPECT_EQ(parse_integer("9223372036854775808").error, ParseError::Range);
}

TEST(ParseNumber, RealTakesDecimalAndScientificText) {
  EXPECT_EQ(parse_real("0.25").value, 0.25);
  EXPECT_EQ(parse_real("-1.5e3").value, -1500.0);
  EXPECT_EQ(parse_real("+2").value, 2.0);
  EXPECT_EQ(parse_real("1E-2").value, 0.01);
  EXPECT_EQ(parse_real(".5").value, 0.5);
  EXPECT_EQ(parse_real("5.").value, 5.0);
  // The exact double the text names: 17 significant digits round-trip (checkpoints rely on it).
  EXPECT_EQ(parse_real("0.10000000000000001").value, 0.1);
  // Not finite, but numbers: readers that need finite values say "not finite", not "not a number".
  EXPECT_TRUE(parse_real("inf"));
  EXPECT_TRUE(std::isinf(parse_real("-inf").value));
  EXPECT_TRUE(std::isnan(parse_real("nan").value));
  // strtod reads leading blanks and hex floats; a '+' before another sign is no number either.
  for (const char* bad : {"", " 1", "1 ", "1,5", "0x1p3", "1e", "e3", "+-1", "-", "1.2.3", "12abc"})
    EXPECT_EQ(parse_real(bad).error, ParseError::Syntax) << "'" << bad << "'";
  EXPECT_EQ(parse_real("1e999").error, ParseError::Range);
  EXPECT_EQ(parse_real("-1e999").error, ParseError::Range);
  EXPECT_EQ(parse_real("1e-400").error, ParseError::Range);
  EXPECT_EQ(parse_real("1e-310").value, 1e-310);
}

TEST(ParseNumber, ParsesAViewWithoutReadingPastIt) {
  // The readers hand over tokens of a larger line: "12 34" seen as its first two characters.
  const char line[] = "12 34";
  EXPECT_EQ(parse_unsigned(std::string_view(line, 2)).value, 12u);
  EXPECT_EQ(parse_real(std::string_view(line, 2)).value, 12.0);
}

}  // namespace
}  // namespace focustune
