#include "smg/cli/usage_errors.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "smg/util/edit_distance.hpp"

namespace smg::cli {
namespace {

/// The chosen command's chain ("smg chain estimate"), deepest last.
std::vector<const CLI::App*> chosen(const CLI::App& app) {
  std::vector<const CLI::App*> out{&app};
  while (!out.back()->get_subcommands().empty()) out.push_back(out.back()->get_subcommands().front());
  return out;
}

std::string command_line(const std::vector<const CLI::App*>& chain) {
  std::string out = "smg";
  for (std::size_t i = 1; i < chain.size(); ++i) out += " " + chain[i]->get_name();
  return out;
}

std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) out.push_back(sub->get_name());
  return out;
}

std::vector<std::string> flag_names(const std::vector<const CLI::App*>& chain) {
  std::vector<std::string> out;
  for (const CLI::App* a : chain)
    for (const CLI::Option* o : a->get_options())
      for (const std::string& name : o->get_lnames()) out.push_back("--" + name);
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

std::string chosen_command(const CLI::App& app) { return command_line(chosen(app)); }

std::string usage_error_message(const CLI::App& app, const CLI::ParseError& error,
                                const std::vector<std::string>& args) {
  const std::vector<const CLI::App*> chain = chosen(app);
  const std::string help = fmt::format("Run '{} --help' for the {}.", command_line(chain),
                                       chain.back()->get_require_subcommand_min() > 0 ? "commands" : "flags");
  // No command chosen where one is needed: name the word that is not one.
  const CLI::App& last = *chain.back();
  if (last.get_require_subcommand_min() > 0 && last.get_subcommands().empty()) {
    std::string word;
    bool after = chain.size() == 1;  // the words after the last chosen command's name
    for (const std::string& a : args) {
      if (!after) {
        after = a == last.get_name();
        continue;
      }
      if (!a.empty() && a[0] != '-') {
        word = a;
        break;
      }
    }
    const std::vector<std::string> names = command_names(last);
    if (word.empty())
      return fmt::format("smg: error: {} needs a command: {}\n{}", command_line(chain), joined(names), help);
    const std::string guess = nearest_name(word, names);
    return fmt::format("smg: error: '{}' is not a command of {}{}; the commands are {}\n{}", word, command_line(chain),
                       guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess), joined(names), help);
  }
  std::string message = error.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&error)) {
    // "The following arguments were not expected: 3 --iteratons": name each unknown flag.
    const std::vector<std::string> flags = flag_names(chain);
    std::vector<std::string> unknown;
    for (const std::string& a : args)
      if (a.size() > 2 && a.rfind("--", 0) == 0) {
        const std::string name = a.substr(0, a.find('='));
        if (std::find(flags.begin(), flags.end(), name) == flags.end()) unknown.push_back(name);
      }
    if (!unknown.empty()) {
      message.clear();
      for (const std::string& u : unknown) {
        const std::string guess = nearest_name(u, flags);
        message += fmt::format("{}{} is not a flag of {}{}", message.empty() ? "" : "; ", u, command_line(chain),
                               guess.empty() ? "" : fmt::format(" (did you mean {}?)", guess));
      }
    }
  }
  return fmt::format("smg: error: {}\n{}", message, help);
}

void refuse_empty_values(const CLI::App& app) {
  const std::vector<const CLI::App*> chain = chosen(app);
  const std::vector<std::string> flags = flag_names(chain);
  for (const CLI::App* a : chain)
    for (const CLI::Option* o : a->get_options()) {
      if (o->count() == 0 || o->get_expected_min() == 0) continue;  // absent, or a flag without a value
      const std::string name = o->get_lnames().empty() ? o->get_name() : "--" + o->get_lnames().front();
      for (const std::string& r : o->results()) {
        if (r.empty()) throw CLI::ValidationError(name, "the value is empty; give one (is a shell variable unset?)");
        // `--out $UNSET --quiet`: the shell drops the empty word and CLI11 takes the next flag as the value.
        const std::string word = r.substr(0, r.find('='));
        if (std::find(flags.begin(), flags.end(), word) != flags.end())
          throw CLI::ValidationError(
              name, fmt::format("the value is the flag {}; give one before it (is a shell variable unset?)", word));
      }
    }
}

void refuse_empty_assignments(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--") return;
    if (a.size() > 3 && a.rfind("--", 0) == 0 && a.find('=') == a.size() - 1)
      throw CLI::ValidationError(a.substr(0, a.size() - 1),
                                 "the value is empty; give one (is a shell variable unset?)");
  }
}

}  // namespace smg::cli
