#pragma once
// A job's settings table (common/settings.h) as a subcommand's options: one CLI11 option per
// setting (positionals required), the help with the default printed from a default-constructed
// options struct, values parsed and range-checked by the table (a bad value is a command-line
// error, exit 2, naming the flag), and the `needs` between them.
#include <CLI/CLI.hpp>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/settings.h"

namespace focustune::cli {

// An option whose words stand for an enum's values (`words`: the word table of the type's own
// header), bound to `value`; the help ends with the word of its current value as the default.
template <class T>
CLI::Option* add_choice_option(CLI::App* cmd, const std::string& flag, T& value,
                               const std::vector<std::pair<std::string, T>>& words, const std::string& help) {
  std::map<std::string, T> table;
  std::string current;
  for (const auto& [word, v] : words) {
    table[word] = v;
    if (v == value) current = word;
  }
  return cmd->add_option(flag, value, help + " (default " + current + ")")->transform(CLI::CheckedTransformer(table));
}

template <class Options>
std::string setting_help(const settings::Setting<Options>& s) {
  const std::string d = s.text(Options{});
  if (s.kind == settings::Kind::Flag || s.positional || d.empty()) return s.help;
  return s.help + " (default " + d + ")";
}

template <class Options>
std::string setting_type(const settings::Setting<Options>& s) {
  switch (s.kind) {
    case settings::Kind::Count: return "UINT";
    case settings::Kind::Number: return "FLOAT";
    case settings::Kind::Choice: {
      std::string t;
      for (const std::string& c : s.choices) t += (t.empty() ? "" : "|") + c;
      return t;
    }
    default: return "TEXT";
  }
}

// `options` and `table` must outlive the parse (the options are written as they are parsed), and
// so must `given` (may be null), which receives the name of every setting the command line sets.
template <class Options>
void add_setting_options(CLI::App* cmd, const std::vector<settings::Setting<Options>>& table, Options& options,
                         std::set<std::string>* given = nullptr) {
  std::map<std::string, CLI::Option*> made;
  for (const settings::Setting<Options>& s : table) {
    if (!s.on_command_line) continue;
    const auto parse = [&s, &options, given](const std::string& word) {
      if (given) given->insert(s.name);
      try {
        s.parse(options, word);
      } catch (const std::exception& e) {  // the table's Error, or anything else: a usage error
        throw CLI::ValidationError(e.what());
      }
    };
    CLI::Option* opt = nullptr;
    if (s.kind == settings::Kind::Flag)
      opt = cmd->add_flag_callback(s.flag(), [parse] { parse("true"); }, setting_help(s));
    else
      opt = cmd->add_option_function<std::string>(s.positional ? s.name : s.flag(), parse, setting_help(s))
                ->type_name(setting_type(s));
    if (s.positional) opt->required();
    made[s.name] = opt;
  }
  for (const settings::Setting<Options>& s : table)
    if (!s.needs.empty() && made.count(s.name) && made.count(s.needs)) made[s.name]->needs(made[s.needs]);
}

}  // namespace focustune::cli
