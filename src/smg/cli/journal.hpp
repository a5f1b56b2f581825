#pragma once
// The journal of a run with --out DIR as the commands keep it (results/run_journal.hpp): read
// with --resume, refused in the way of a new run, written after the run's steps, and named in
// the note an interrupt prints (cli/interrupt.hpp). Shared by smg price and smg learn.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace smg::cli {

struct KeptJournal {
  /// The state to resume from (--resume), else empty.
  std::vector<std::byte> resume;
  /// Writes a state, `kept` saying what it keeps ("3 of 9 grid points are"); empty with several
  /// processes (a run of several keeps none).
  std::function<void(std::span<const std::byte> state, const std::string& kept)> save;
};

/// From a --resume run's start, before the scenario is read: an interrupt then says that the
/// journal at `journal` (if there is one) is kept, as it is (it is only read until the run saves).
void note_kept_journal(const std::filesystem::path& journal);

/// The journal of smg `command` at `journal` for the run `run`. With `resume` its state (Error
/// when there is none or it is another run's), the interrupt note saying `resumed_kept` is kept;
/// without it, an Error when a journal is in the way (it is left untouched).
KeptJournal keep_journal(const std::filesystem::path& journal, const std::string& command, const std::string& run,
                         bool resume, const std::string& resumed_kept);

/// The run is whole and its outputs written: its journal has done its work (removed; an
/// interrupt no longer names it). Until then an interrupt, also while the outputs are
/// written, says the journal is kept.
void remove_journal(const std::filesystem::path& journal);

}  // namespace smg::cli
