#pragma once
// The journal of a long run with --out DIR (docs/output-format.md "Journal"; issue 24: long runs
// keep their work): the file DIR.smg-journal beside the output folder, rewritten atomically
// after the run's steps (smg price on the storage game: leader/storage_pricing.hpp
// StoragePricingJournal; smg learn: storage_game/learning_journal.hpp StorageJournal), removed
// once DIR is written. An interrupted run leaves it; `--resume` continues from it to the bytes
// of a run never stopped. Its first line names the format and the command
// ("smg price journal 1", "smg learn journal 1"), its second the run it belongs to (one line
// of JSON: the version, the scenario's SHA-256 and the options that shape the run); the run's
// state follows as bytes.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// DIR.smg-journal for --out DIR (a trailing slash ignored).
std::filesystem::path journal_path(const std::filesystem::path& out);

/// The run a journal of smg price belongs to: one line of JSON.
std::string price_journal_run(const Scenario& scenario, const app::PriceSettings& settings);
/// The run a journal of smg learn belongs to: one line of JSON (every option of
/// learn_options() as its value's text, and track_users).
std::string learn_journal_run(const Scenario& scenario, const app::LearnSettings& settings);

/// Writes the journal of `command` ("price", "learn") atomically (an interrupt while it is
/// written leaves the previous one).
void write_run_journal(const std::filesystem::path& path, std::string_view command, const std::string& run,
                       std::span<const std::byte> state);

/// The state of the journal of `command` at `path` for the run `run`. Throws smg::Error naming
/// the file when there is none, it is not a journal of smg `command`, or it belongs to another
/// run (saying what differs: the scenario, the version, the first option that differs).
std::vector<std::byte> read_run_journal(const std::filesystem::path& path, std::string_view command,
                                        const std::string& run);

}  // namespace smg
