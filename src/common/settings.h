#pragma once
// A job's settings, each described once: its name, the member of the options struct it binds,
// its help, its kind and accepted range, and which records keep it. Everything that shows, checks
// or records a setting reads that one description (mapping/map_settings.h has `map`'s): the
// command's options and their help (defaults printed from a default-constructed options struct),
// the range checks, checkpoints, map metadata and the stats JSON.
//
//   count<MapOptions>("batch", FT_SETTING_FIELD(training.batch), 1, 65536, "Instances per iteration",
//                     kMapMetadata | kCheckpoint | kStatsJson)
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/json_writer.h"
#include "common/number_text.h"
#include "common/parse_number.h"
#include "common/word_list.h"

namespace focustune::settings {

// Where a setting is recorded (a bit set).
enum Record : unsigned {
  kNowhere = 0,
  kMapMetadata = 1u << 0,  // the map file's metadata (`focustune info` shows it)
  kCheckpoint = 1u << 1,   // a checkpoint's settings, on which a resumed run must agree
  kStatsJson = 1u << 2,    // the stats file of the job (`map --json`)
  kPlan = 1u << 3,         // a mapping plan's settings, which every part map of it is made with
};
constexpr unsigned kEverywhere = kMapMetadata | kCheckpoint | kStatsJson;

enum class Kind { Count, Number, Flag, Text, Choice };

template <class Options>
struct Setting {
  std::string name;   // the key in every record; the command's --name, with '-' for '_'
  std::string field;  // the member it binds, e.g. "training.batch"
  std::string help;   // what it does; the command appends the default, printed from the value
  Kind kind = Kind::Text;
  unsigned records = kNowhere;
  bool positional = false;       // a required positional argument of the command, not --name
  bool on_command_line = true;   // false: set by programs only (tests, embedders)
  std::string needs;             // a setting it only makes sense with
  double min = 0, max = 0;       // Count, Number: the accepted range, inclusive
  bool above_min = false;        // Number: min itself is refused (a positive radius)
  std::vector<std::string> choices;  // Choice: the words accepted

  // The bound member, seen through the builders below.
  std::function<std::string(const Options&)> text;   // for a person: help, map metadata (6 digits)
  std::function<std::string(const Options&)> exact;  // every bit: checkpoints
  std::function<std::string(const Options&)> json;   // a JSON value
  // From a word of the command line, range-checked: Error(InvalidArgument) naming the flag.
  std::function<void(Options&, const std::string&)> parse;
  // Error(InvalidArgument) naming the flag when the member is outside the range.
  std::function<void(const Options&)> check;
  // False where this run does not use the setting (a focus radius under uniform sampling): no
  // record keeps it, so a resume does not refuse over it and maps do not claim it.
  std::function<bool(const Options&)> applies = [](const Options&) { return true; };

  std::string flag() const {
    std::string f = "--" + name;
    for (char& c : f)
      if (c == '_') c = '-';
    return f;
  }
  Setting&& as_positional() && {
    positional = true;
    return std::move(*this);
  }
  Setting&& not_on_command_line() && {
    on_command_line = false;
    return std::move(*this);
  }
  Setting&& needing(std::string other) && {
    needs = std::move(other);
    return std::move(*this);
  }
  Setting&& applying_if(std::function<bool(const Options&)> p) && {
    applies = std::move(p);
    return std::move(*this);
  }
};

// The member path as text and an accessor that works on const and non-const options alike.
#define FT_SETTING_FIELD(path) #path, [](auto& o) -> auto& { return o.path; }

namespace detail {

inline std::string range_text(double lo, double hi, bool above_lo, bool integer) {
  const auto num = [&](double v) { return integer ? std::to_string(uint64_t(v)) : number_text(v, 6); };
  const bool unbounded = hi == std::numeric_limits<double>::infinity() || hi >= 1.8e19;
  if (above_lo) return "above " + num(lo) + (unbounded ? "" : " and at most " + num(hi));
  if (unbounded) return "at least " + num(lo);
  return "in " + num(lo) + ".." + num(hi);
}

}  // namespace detail

// A whole number (uint32_t or uint64_t member) in [min, max].
template <class Options, class Member>
Setting<Options> count(std::string name, std::string field, Member member, uint64_t min, uint64_t max,
                       std::string help, unsigned records) {
  using T = std::decay_t<decltype(member(std::declval<Options&>()))>;
  static_assert(std::is_integral_v<T> && std::is_unsigned_v<T>, "count settings bind unsigned members");
  if (max > std::numeric_limits<T>::max()) max = std::numeric_limits<T>::max();
  Setting<Options> s{std::move(name), std::move(field), std::move(help), Kind::Count, records};
  s.min = double(min);
  s.max = double(max);
  const std::string flag = s.flag(), range = detail::range_text(s.min, s.max, false, true);
  s.text = s.exact = s.json = [member](const Options& o) { return std::to_string(member(o)); };
  s.check = [member, min, max, flag, range](const Options& o) {
    const uint64_t v = member(o);
    if (v < min || v > max) fail(ErrorCode::InvalidArgument, flag + " must be " + range + ", not " + std::to_string(v));
  };
  s.parse = [member, flag, range, check = s.check](Options& o, const std::string& word) {
    const Parsed<uint64_t> v = parse_unsigned(word);
    if (v.error == ParseError::Syntax) fail(ErrorCode::InvalidArgument, flag + " takes a whole number, not '" + word + "'");
    if (!v || v.value > std::numeric_limits<T>::max())
      fail(ErrorCode::InvalidArgument, flag + " must be " + range + ", not " + word);
    member(o) = T(v.value);
    check(o);
  };
  return s;
}

// A real number (double member) in [min, max], or (min, max] with above_min.
template <class Options, class Member>
Setting<Options> number(std::string name, std::string field, Member member, double min, double max, bool above_min,
                        std::string help, unsigned records) {
  Setting<Options> s{std::move(name), std::move(field), std::move(help), Kind::Number, records};
  s.min = min;
  s.max = max;
  s.above_min = above_min;
  const std::string flag = s.flag(), range = detail::range_text(min, max, above_min, false);
  s.text = [member](const Options& o) { return number_text(member(o), 6); };
  s.exact = [member](const Options& o) { return number_text(member(o), 17); };
  s.json = [member](const Options& o) { return json_number(member(o)); };
  s.check = [member, min, max, above_min, flag, range](const Options& o) {
    const double v = member(o);
    if (!std::isfinite(v) || v < min || v > max || (above_min && v == min))
      fail(ErrorCode::InvalidArgument, flag + " must be " + range + ", not " + number_text(v, 6));
  };
  s.parse = [member, flag, range, check = s.check](Options& o, const std::string& word) {
    const Parsed<double> v = parse_real(word);
    if (v.error == ParseError::Syntax) fail(ErrorCode::InvalidArgument, flag + " takes a number, not '" + word + "'");
    if (!v) fail(ErrorCode::InvalidArgument, flag + " must be " + range + ", not " + word);
    member(o) = v.value;
    check(o);
  };
  return s;
}

// An on/off switch (bool member); on the command line, the flag alone turns it on.
template <class Options, class Member>
Setting<Options> flag(std::string name, std::string field, Member member, std::string help, unsigned records) {
  Setting<Options> s{std::move(name), std::move(field), std::move(help), Kind::Flag, records};
  s.text = s.exact = s.json = [member](const Options& o) { return std::string(member(o) ? "true" : "false"); };
  s.check = [](const Options&) {};
  const std::string flag_name = s.flag();
  s.parse = [member, flag_name](Options& o, const std::string& word) {
    if (word != "true" && word != "false") fail(ErrorCode::InvalidArgument, flag_name + " is on or off, not '" + word + "'");
    member(o) = word == "true";
  };
  return s;
}

// Free text: a path or a name (std::string member).
template <class Options, class Member>
Setting<Options> text(std::string name, std::string field, Member member, std::string help, unsigned records) {
  Setting<Options> s{std::move(name), std::move(field), std::move(help), Kind::Text, records};
  s.text = s.exact = [member](const Options& o) { return std::string(member(o)); };
  s.json = [member](const Options& o) { return json_string(member(o)); };
  s.check = [](const Options&) {};
  s.parse = [member](Options& o, const std::string& word) { member(o) = word; };
  return s;
}

// One of a few words, each standing for a value of the member (an enum, or a std::string whose
// value is the word itself).
template <class Options, class Member, class Value>
Setting<Options> choice(std::string name, std::string field, Member member, std::vector<std::pair<std::string, Value>> words,
                        std::string help, unsigned records) {
  Setting<Options> s{std::move(name), std::move(field), std::move(help), Kind::Choice, records};
  for (const auto& w : words) s.choices.push_back(w.first);
  const std::string listed = or_list(s.choices);
  const std::string flag = s.flag();
  s.text = s.exact = [member, words](const Options& o) {
    for (const auto& w : words)
      if (w.second == member(o)) return w.first;
    return std::string("?");
  };
  s.json = [text = s.text](const Options& o) { return json_string(text(o)); };
  s.check = [member, words, flag, listed](const Options& o) {
    for (const auto& w : words)
      if (w.second == member(o)) return;
    fail(ErrorCode::InvalidArgument, flag + " must be " + listed);
  };
  s.parse = [member, words, flag, listed](Options& o, const std::string& word) {
    for (const auto& w : words)
      if (w.first == word) {
        member(o) = w.second;
        return;
      }
    fail(ErrorCode::InvalidArgument, flag + " must be " + listed + ", not '" + word + "'");
  };
  return s;
}

}  // namespace focustune::settings
