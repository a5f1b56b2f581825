#pragma once
// The outputs of `smg price` (docs/output-format.md): the JSON document, the table on the
// terminal and the files of `--out DIR`, each written atomically:
//   price.json   the grid, the best point with its certificate, where it lies on the grid,
//                the refinement (if any) and, on the storage game, the options used;
//   grid.csv     one row per grid point;
//   policy.json  storage game only: the learned policy at the answer (the refined point if the
//                refinement improved on the grid, else the best grid point).
// On the demand game G2 the documents of the grid search are those of solution_json /
// solution_table, with the refinement added.

#include <filesystem>
#include <ostream>
#include <string>

#include "smg/app/price.hpp"
#include "smg/results/solution_json.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// `metadata`: the block of results/metadata.hpp (price_metadata). Built in memory (Python,
/// tests); the files and stdout stream it (write_price_json).
Json price_json(const Scenario& scenario, const app::PriceResult& result, const Json& metadata);
/// price_json's document streamed to `out`: the bytes of its dump(2) (no final newline), without
/// the document or its text in memory, however many grid points and stages it has.
void write_price_json(std::ostream& out, const Scenario& scenario, const app::PriceResult& result,
                      const Json& metadata);
/// price.json's "constraints" (G2 with constraints): what was given, each one at the answer,
/// those that bind, the best point of all, the bills' flat price.
Json constraints_json(const app::PriceResult& result);
/// price.json's "nashconv_bound" of an answer on the storage game (beside its NashConv and its
/// tree_certificate): the bound per user and summed, its class, `certificate` (true when every
/// path was enumerated, "statistical" when sampled), paths, seed, penalty, standard error,
/// confidence_bound (mean + 2·SE) and confidence_level.
Json price_bound_json(const RelaxationBound& bound);
/// The table on stdout, written row by row (a 7000 × 1000 grid is 7·10^6 cells, never held
/// whole); price_table is the same text as a string (tests).
void write_price_table(std::ostream& out, const Scenario& scenario, const app::PriceResult& result);
std::string price_table(const Scenario& scenario, const app::PriceResult& result);
void write_price_files(const std::filesystem::path& dir, const Scenario& scenario, const app::PriceResult& result,
                       const Json& metadata);

}  // namespace smg
