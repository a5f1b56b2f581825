// Solves a scenario through the installed library's app layer and prints U and the version.
#include <cstdio>

#include "smg/app/solve.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/version.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const smg::Scenario scenario = smg::load_scenario(argv[1]);
  const smg::app::SolveResult r = smg::app::solve(scenario);
  std::printf("smg %s: U = %.6f, NE gap = %g\n", smg::version_string().c_str(), *r.solution.leader_payoff,
              *r.solution.ne_gap);
  return 0;
}
