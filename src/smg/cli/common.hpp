#pragma once
// What the sub-commands share: settings fields as flags (their names from app/field_names),
// list arguments, the lower-level solver flags, progress on stderr.

#include <algorithm>
#include <array>
#include <charconv>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <type_traits>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "smg/app/field_names.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/option_table.hpp"
#include "smg/app/progress.hpp"
#include "smg/app/solve.hpp"

namespace smg::cli {

/// The one reading of a number typed on the command line, for every numeric flag and every
/// element of a list or range: decimal (std::from_chars, general format: no hexadecimal
/// "0x13", no leading space or '+', no locale), subnormals such as 5e-324 kept, "inf" and
/// "nan" read (the settings refuse them where a finite number is needed). Sets `value` and
/// returns "", or returns why `text` is not such a number ("\"0x13\" is not a decimal number").
std::string read_decimal(const std::string& text, double& value);

namespace setting_checks {
/// The integer type of a setting (T or std::optional<T>), void if it is none.
template <class T>
struct integer {
  using type = std::conditional_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, T, void>;
};
template <class T>
struct integer<std::optional<T>> : integer<T> {};

/// A decimal integer that fits T: CLI11 2.1 would wrap "-1" into an unsigned 2^64 − 1, clamp
/// a value beyond the type's range and read "010" as octal.
template <class T>
CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty()) return "the value is empty; give one (is a shell variable unset?)";
        if (std::is_unsigned_v<T> && text.find('-') != std::string::npos)
          return fmt::format("value {} is not allowed, must be ≥ 0", text);
        T value{};
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (error == std::errc::result_out_of_range)
          return fmt::format("value {} is out of range, must be in {}..{}", text, std::numeric_limits<T>::min(),
                             std::numeric_limits<T>::max());
        if (error != std::errc() || end != text.data() + text.size() || (text.size() > 1 && text[0] == '0'))
          return fmt::format("\"{}\" is not a whole number (decimal digits)", text);
        return {};
      },
      "", "whole number");
}

/// A floating-point setting (T or std::optional<T>).
template <class T>
struct floating : std::is_floating_point<T> {};
template <class T>
struct floating<std::optional<T>> : floating<T> {};

/// A number as read_decimal reads it: CLI11 2.1 reads with strtold, which takes "0x13" as 19
/// and " 1" as 1.
CLI::Validator decimal_number();
}  // namespace setting_checks

/// Adds the flag of settings field `field` (app/field_names: `max_iterations` → --max-iterations).
/// An integer field takes decimal digits only, within its type's range: a negative value for
/// an unsigned field is refused (exit 2, "value -1 is not allowed, must be ≥ 0"), not wrapped;
/// a floating-point field takes a decimal number (read_decimal: "0x13" is refused, not 19).
template <class T>
CLI::Option* add_setting(CLI::App& command, std::string_view field, T& value, const std::string& help) {
  CLI::Option* option = command.add_option(app::field_name(field, app::FieldStyle::Flag), value, help);
  using Integer = typename setting_checks::integer<T>::type;
  if constexpr (!std::is_void_v<Integer>) option->check(setting_checks::whole_number<Integer>());
  if constexpr (setting_checks::floating<T>::value) option->check(setting_checks::decimal_number());
  return option;
}

/// A value among `names` (the choices shown as {a,b} in --help); else "\"x\" is not known, must be a
/// or b (did you mean a?)".
CLI::Validator one_of(std::vector<std::string> names);

/// The flags of a job's options table (app/option_table.hpp) on `settings`, but those named in
/// `except`: each --name with its help and real default; a text option with choices accepts
/// only them (exit 2).
template <class S>
void add_options(CLI::App& command, const app::OptionTable<S>& table, S& settings,
                 const std::vector<std::string>& except = {}) {
  for (const app::OptionRecord<S>& r : table.records()) {
    if (std::find(except.begin(), except.end(), r.name) != except.end()) continue;
    CLI::Option* option = std::visit(
        [&](const auto& ref) { return add_setting(command, r.name, ref(settings), app::OptionTable<S>::help_text(r)); },
        r.ref);
    if (!r.choices.empty()) {
      std::vector<std::string> names;
      for (const app::Choice& c : r.choices) names.push_back(c.name);
      option->check(one_of(names));
    }
  }
}

/// "19,20,21" or a range "from:to:count" (e.g. "10:30:21"). Throws SettingsError naming `field`.
std::vector<double> parse_list(const std::string& text, const std::string& field);

/// "low:high" (e.g. "19:21"), as given: whether low ≤ high is the settings' check. Throws
/// SettingsError naming `field`.
std::array<double, 2> parse_bounds(const std::string& text, const std::string& field);
/// "1,241,300": users numbered from 1. Throws SettingsError naming `field`.
std::vector<std::size_t> parse_users(const std::string& text, const std::string& field);

/// What a command says on stderr (stdout stays byte-for-byte reproducible):
///   --quiet    nothing but errors;
///   (default)  progress and notes (timings) when stderr is a terminal;
///   --verbose  notes also when it is not, and details (the options resolved, files written);
///   --progress (of the main app, force_progress) progress also when stderr is not a terminal,
///              as plain lines a batch log can keep ("smg learn: FP+MDP iteration 120/1000",
///              at most one a second). --quiet silences it too.
struct Logging {
  bool quiet = false, verbose = false;
};

/// --quiet and --verbose (they exclude each other).
void add_logging_flags(CLI::App& command, Logging& logging);

/// --progress (of the main app): progress on stderr also when it is not a terminal.
extern bool force_progress;

/// The last step the job reported ("FP+MDP iteration 37/1000", a report phase, …), or
/// "before any progress was reported": for the out-of-memory message.
std::string current_activity();

/// A note on stderr (e.g. a timing): on a terminal unless --quiet, always with --verbose.
/// Whether this process writes the results and says progress and notes: the one process of a
/// plain run, the first of an mpirun (util/process_group.hpp); the others compute their part.
bool writes_results();

void note(const Logging& logging, const std::string& line);
/// A detail on stderr, with --verbose only.
void detail(const Logging& logging, const std::string& line);

/// Progress on stderr (see Logging): on a terminal one updating line "what done/total" (at
/// most 10 updates a second), FIP as "FIP iteration k, max dV = x"; each phase of a job as
/// "smg CMD: phase" on its own line. Always a callback: it keeps the last step for the
/// out-of-memory message.
app::ProgressCallback progress_printer(const Logging& logging, std::string command);

}  // namespace smg::cli
