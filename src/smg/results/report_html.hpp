#pragma once
// The page of `smg report` (docs/report.md): one self-contained HTML file with the
// scenario summary, warnings, tables of the key numbers and of demand response, and the
// figures. It links only files given here, by paths relative to the report directory, so the
// page opens from the file system; the style sheet is inline. Every quantity says its unit
// (the scenario's [units], else "units of the scenario").

#include <cstdint>

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "smg/app/report.hpp"
#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/information_relaxation.hpp"

namespace smg {

/// One figure: a PNG relative to the report directory, a title, a caption (plain text) and
/// the same figure in other formats (SVG, PDF), linked from it.
struct ReportFigure {
  std::string file;
  std::string title;
  std::string caption;
  std::vector<std::string> versions;
};

/// A result file listed at the end of the page (relative path) with what it holds.
struct ReportFile {
  std::string file;
  std::string what;
};

/// Everything the page shows. Pointers are optional parts (null: not run).
struct ReportPage {
  std::string scenario_file;                           ///< as given on the command line
  const Scenario* scenario = nullptr;                  ///< required
  const DemandGameSolution* equilibrium = nullptr;     ///< the G2 solve with profiles (null: G2 does not apply)
  const DemandGameSolution* fip = nullptr;             ///< FIP's equilibrium, if run
  const PricingSearchResult* pricing = nullptr;        ///< the (α, β) grid search against G2, if run
  const app::PriceResult* storage_pricing = nullptr;   ///< the grid search against the storage game G1, if run
  const app::PriceResult* storage_pricing_without = nullptr;  ///< the same without the batteries, if run
  const StorageLearning* learning = nullptr;      ///< FP + MDP on the storage game G1, if run
  const ProfileEvaluation* learning_values = nullptr;  ///< its final policy evaluated (with `learning`)
  const StorageGame* learning_game = nullptr;          ///< the game it learned (with `learning`)
  const RelaxationBound* learning_bound = nullptr;     ///< its final policy's NashConv bound (with `learning`)
  std::uint64_t learning_seed = 1;
  const std::vector<app::TariffIndicators>* indicators = nullptr;  ///< demand response, if any
  const app::DemandResponse* demand_response = nullptr;            ///< the flat-tariff baseline, if any
  std::vector<ReportFigure> figures;
  std::vector<std::string> warnings;  ///< what a reader must not miss (plain text)
  std::vector<std::string> notes;     ///< what is left out and why (plain text)
  std::vector<ReportFile> files;
};

/// The whole page, written to `out` section by section (its table of contents, which precedes
/// the sections, from a first pass that writes nothing). Throws smg::Error, before writing, if the
/// scenario is missing, or both the equilibrium and the learning result are.
/// report_html is the same text as a string (tests).
void write_report_html(std::ostream& out, const ReportPage& page);
std::string report_html(const ReportPage& page);

/// `text` with &, <, >, " and ' escaped for HTML text and attribute values.
std::string html_escape(std::string_view text);

/// The units of quantities as the page and the figures name them: the scenario's [units], or
/// "… units of the scenario" for what is not named.
struct UnitNames {
  std::string energy, money, price;  ///< e.g. "kWh", "EUR", "EUR/kWh"
  std::string stage;                 ///< the stage length, e.g. "1 h"; "" when not given
  explicit UnitNames(const Units& units);
};

}  // namespace smg
