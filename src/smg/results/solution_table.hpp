#pragma once
// Human-readable tables of results for the terminal. The tables that grow with the input (a
// row per stage game, a cell per grid point) are written row by row to a stream (stdout), never
// held whole; the string forms are for tests and Python.

#include <ostream>
#include <string>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// "NAME: n users, T stages x L renewable levels", the first line of every table.
std::string scenario_heading(const Scenario& scenario);
/// The rows of solution_table below: t, level, ω, e, Pr(e), demand, price, controllable, NE gap.
void write_stage_rows(std::ostream& out, const DemandGameSolution& solution);
/// One row per stage and renewable level: probability, total demand, price, controllable
/// generation, NE gap; then the certificate, U and the selection used.
void write_solution_table(std::ostream& out, const Scenario& scenario, const DemandGameSolution& solution);
std::string solution_table(const Scenario& scenario, const DemandGameSolution& solution);
/// The U grid (rows α, columns β) and the best point.
void write_pricing_table(std::ostream& out, const Scenario& scenario, const PricingSearchResult& result);
std::string pricing_table(const Scenario& scenario, const PricingSearchResult& result);
/// "warning: the best point lies on the grid's edge (…) …" with a newline; "" when inside.
std::string grid_edge_warning(const PricingGridEdge& edge);

}  // namespace smg
