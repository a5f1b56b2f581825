#include "smg/results/run_journal.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// The first line: "smg price journal 1" (unchanged since the first journals), "smg learn journal 1".
std::string header(std::string_view command) { return fmt::format("smg {} journal 1", command); }

/// The first key whose value differs between two runs, as "key saved (this run: now)" (nested
/// keys as "learning.iterations"); the scenario and the version first.
std::string difference(const Json& saved, const Json& now, const std::string& prefix = "") {
  const auto said = [&](const std::string& key, const Json& before, const Json& after) {
    if (before.is_object() && after.is_object()) return difference(before, after, prefix + key + ".");
    return fmt::format("{}{} {} (this run: {})", prefix, key, before.dump(), after.dump());
  };
  if (prefix.empty())
    for (const char* key : {"scenario_sha256", "smg_version"})
      if (saved.value(key, Json()) != now.value(key, Json()))
        return said(key, saved.value(key, Json()), now.value(key, Json()));
  for (const auto& [key, value] : now.items())
    if (saved.value(key, Json()) != value) return said(key, saved.value(key, Json()), value);
  for (const auto& [key, value] : saved.items())
    if (!now.contains(key)) return said(key, value, Json("none"));
  return "its options";
}

}  // namespace

std::filesystem::path journal_path(const std::filesystem::path& out) {
  std::filesystem::path dir = out.lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "results/"
  return dir.parent_path() / (dir.filename().string() + ".smg-journal");
}

std::string price_journal_run(const Scenario& scenario, const app::PriceSettings& settings) {
  Json run{{"smg_version", version_metadata()["smg_version"]},
           {"scenario_sha256", scenario.source_sha256},
           {"without_storage", settings.without_storage}};
  run.update(storage_pricing_options_json(settings.storage_options(scenario)));
  return run.dump();
}

std::string learn_journal_run(const Scenario& scenario, const app::LearnSettings& settings) {
  Json run{{"smg_version", version_metadata()["smg_version"]}, {"scenario_sha256", scenario.source_sha256}};
  const auto& table = app::learn_options();
  for (const auto& record : table.records()) run[record.name] = table.value_text(record, settings);
  run["track_users"] = settings.track_users ? Json(*settings.track_users) : Json("auto");
  return run.dump();
}

void write_run_journal(const std::filesystem::path& path, std::string_view command, const std::string& run,
                       std::span<const std::byte> state) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << header(command) << '\n' << run << '\n';
    out.write(reinterpret_cast<const char*>(state.data()), static_cast<std::streamsize>(state.size()));
  });
}

std::vector<std::byte> read_run_journal(const std::filesystem::path& path, std::string_view command,
                                        const std::string& run) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(
        fmt::format("{}: there is no journal to resume (--resume continues a run of smg {} --out that was "
                    "interrupted; without it the run starts from the beginning)",
                    path.string(), command));
  std::string first, saved_run;
  std::getline(in, first);
  if (first != header(command))
    throw Error(fmt::format("{}: is not a journal of smg {} (its first line should be '{}')", path.string(), command,
                            header(command)));
  std::getline(in, saved_run);
  if (saved_run != run) {
    const Json saved = Json::parse(saved_run, nullptr, false), now = Json::parse(run);
    const std::string what = saved.is_discarded() || !saved.is_object() ? "an unreadable run" : difference(saved, now);
    throw Error(
        fmt::format("{}: belongs to another run ({}); resume with the scenario and options it was started "
                    "with, or remove it to start again",
                    path.string(), what));
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> state(bytes.size());
  if (!bytes.empty()) std::memcpy(state.data(), bytes.data(), bytes.size());
  return state;
}

}  // namespace smg
