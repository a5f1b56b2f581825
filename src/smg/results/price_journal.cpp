#include "smg/results/price_journal.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

constexpr std::string_view kHeader = "smg price journal 1\n";

}  // namespace

std::filesystem::path price_journal_path(const std::filesystem::path& out) {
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

void write_price_journal(const std::filesystem::path& path, const std::string& run, std::span<const std::byte> state) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << kHeader << run << '\n';
    out.write(reinterpret_cast<const char*>(state.data()), static_cast<std::streamsize>(state.size()));
  });
}

std::vector<std::byte> read_price_journal(const std::filesystem::path& path, const std::string& run) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(fmt::format("{}: there is no journal to resume (--resume continues a run of smg price --out that was "
                            "interrupted; without it the run starts from the first point)",
                            path.string()));
  std::string header, saved_run;
  std::getline(in, header);
  if (header + '\n' != kHeader)
    throw Error(fmt::format("{}: is not a journal of smg price (its first line should be '{}')", path.string(),
                            kHeader.substr(0, kHeader.size() - 1)));
  std::getline(in, saved_run);
  if (saved_run != run) {
    std::string what = "its options";
    const Json saved = Json::parse(saved_run, nullptr, false), now = Json::parse(run);
    if (saved.is_discarded()) {
      what = "an unreadable run";
    } else {
      for (const char* key : {"scenario_sha256", "smg_version", "without_storage"})
        if (saved.value(key, Json()) != now[key]) {
          what = fmt::format("{} {} (this run: {})", key, saved.value(key, Json()).dump(), now[key].dump());
          break;
        }
    }
    throw Error(fmt::format("{}: belongs to another run ({}); resume with the scenario and options it was started "
                            "with, or remove it to start again",
                            path.string(), what));
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> state(bytes.size());
  if (!bytes.empty()) std::memcpy(state.data(), bytes.data(), bytes.size());
  return state;
}

}  // namespace smg
