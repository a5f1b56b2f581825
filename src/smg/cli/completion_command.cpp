// smg completion bash|zsh: a shell completion script made from the commands and flags as they
// are declared (so it never lists a flag smg does not have). Source it, e.g.
//   source <(smg completion bash)      or, for zsh:   source <(smg completion zsh)
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"

namespace smg::cli {
namespace {

std::vector<const CLI::App*> subcommands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App*) { return true; });
}

std::string flags_of(const CLI::App& app) {
  std::string out;
  for (const CLI::Option* o : app.get_options())
    for (const std::string& name : o->get_lnames()) out += (out.empty() ? "--" : " --") + name;
  return out;
}

/// `case "$path" in ...`: the words that may follow each command path ("smg", "smg chain", …).
void cases(const CLI::App& app, const std::string& path, std::string& out) {
  std::string words;
  for (const CLI::App* sub : subcommands(app)) words += (words.empty() ? "" : " ") + sub->get_name();
  const std::string flags = flags_of(app);
  out +=
      fmt::format("    \"{}\") words=\"{}{}{}\" ;;\n", path, words, words.empty() || flags.empty() ? "" : " ", flags);
  for (const CLI::App* sub : subcommands(app)) cases(*sub, path + " " + sub->get_name(), out);
}

std::string bash_script(const CLI::App& root) {
  std::string body;
  cases(root, "smg", body);
  return fmt::format(R"(# bash completion for smg (smg completion bash); zsh: smg completion zsh
_smg() {{
  local cur=${{COMP_WORDS[COMP_CWORD]}} path=smg word words i
  for ((i = 1; i < COMP_CWORD; i++)); do
    word=${{COMP_WORDS[i]}}
    case "$path $word" in
{}    esac
  done
  case "$path" in
{}  esac
  if [[ $cur == -* || -n $words ]]; then
    COMPREPLY=($(compgen -W "$words" -- "$cur"))
  fi
  [[ $cur != -* ]] && COMPREPLY+=($(compgen -f -- "$cur"))
}}
complete -F _smg smg
)",
                     [&] {
                       std::string known;
                       std::vector<std::pair<std::string, const CLI::App*>> stack{{"smg", &root}};
                       while (!stack.empty()) {
                         auto [p, a] = stack.back();
                         stack.pop_back();
                         for (const CLI::App* sub : subcommands(*a)) {
                           const std::string q = p + " " + sub->get_name();
                           known += fmt::format("      \"{}\") path=\"{}\" ;;\n", q, q);
                           stack.emplace_back(q, sub);
                         }
                       }
                       return known;
                     }(),
                     body);
}

}  // namespace

void add_completion_command(CLI::App& app) {
  auto shell = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("completion", "Print a shell completion script: source <(smg completion bash)");
  cmd->add_option("SHELL", *shell, "bash or zsh")->required()->check(one_of({"bash", "zsh"}));
  cmd->callback([&app, shell] {
    // zsh reads bash completions through bashcompinit.
    if (*shell == "zsh") std::cout << "autoload -U +X bashcompinit && bashcompinit\n";
    std::cout << bash_script(app);
  });
}

}  // namespace smg::cli
