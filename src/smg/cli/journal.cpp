#include "smg/cli/journal.hpp"

#include <fmt/format.h>

#include "smg/cli/interrupt.hpp"
#include "smg/results/run_journal.hpp"
#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg::cli {

KeptJournal keep_journal(const std::filesystem::path& journal, const std::string& command, const std::string& run,
                         bool resume, const std::string& resumed_kept) {
  const auto note = [journal](const std::string& kept) {
    set_interrupt_note(
        fmt::format("{} kept in {}; run the same command with --resume to continue", kept, journal.string()));
  };
  KeptJournal kept;
  if (resume) {
    kept.resume = read_run_journal(journal, command, run);
    note(resumed_kept);
  } else if (std::filesystem::exists(journal)) {
    throw Error(
        fmt::format("{}: holds the journal of an interrupted run; add --resume to continue it, or remove "
                    "it to start again",
                    journal.string()));
  }
  if (processes().size() > 1) return kept;
  kept.save = [journal, command, run, note](std::span<const std::byte> state, const std::string& what) {
    write_run_journal(journal, command, run, state);
    note(what);
  };
  return kept;
}

void note_kept_journal(const std::filesystem::path& journal) {
  std::error_code ignored;
  if (std::filesystem::exists(journal, ignored))
    set_interrupt_note(fmt::format("the journal {} is kept; run the same command with --resume to continue",
                                   journal.string()));
}

void remove_journal(const std::filesystem::path& journal) {
  std::error_code ignored;
  std::filesystem::remove(journal, ignored);
  set_interrupt_note("");
}

}  // namespace smg::cli
