#pragma once
// The journal of `smg price --out DIR` on the storage game (docs/output-format.md "Journal"):
// the file DIR.smg-journal beside the output folder, rewritten atomically after the search's
// steps (leader/storage_pricing.hpp StoragePricingJournal), removed once DIR is written. An
// interrupted run leaves it; `--resume` continues from it to the bytes of a run never stopped.
// Its first line names the format, its second the run it belongs to (the version, the
// scenario's SHA-256 and the options that shape the grid's points); the search's state follows.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "smg/app/price.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// DIR.smg-journal for --out DIR (a trailing slash ignored).
std::filesystem::path price_journal_path(const std::filesystem::path& out);

/// The run a journal belongs to: one line of JSON.
std::string price_journal_run(const Scenario& scenario, const app::PriceSettings& settings);

/// Writes the journal atomically (an interrupt while it is written leaves the previous one).
void write_price_journal(const std::filesystem::path& path, const std::string& run, std::span<const std::byte> state);

/// The state of the journal at `path` for the run `run`. Throws smg::Error naming the file when
/// there is none, it is not a journal of smg price, or it belongs to another run (saying what
/// differs: the scenario, the version, the options).
std::vector<std::byte> read_price_journal(const std::filesystem::path& path, const std::string& run);

}  // namespace smg
