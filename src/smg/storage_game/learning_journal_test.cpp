#include "smg/storage_game/learning_journal.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/storage_solver.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// The first field in which two learnings differ (timings aside), or "": doubles compared with
/// ==, so "" is bit-equal policies, beliefs, NashConv (CCE gap) points and traces.
std::string difference(const StorageLearning& a, const StorageLearning& b) {
  if (a.policy.probability != b.policy.probability) return "policy";
  if (a.beliefs != b.beliefs) return "beliefs";
  if (a.nashconv.size() != b.nashconv.size()) return "nashconv count";
  for (std::size_t j = 0; j < a.nashconv.size(); ++j)
    if (a.nashconv[j].iteration != b.nashconv[j].iteration ||
        a.nashconv[j].sum_over_users != b.nashconv[j].sum_over_users ||
        a.nashconv[j].mean_per_user != b.nashconv[j].mean_per_user || a.nashconv[j].method != b.nashconv[j].method ||
        a.nashconv[j].certificate != b.nashconv[j].certificate)
      return "nashconv " + std::to_string(j);
  if (a.cce_gap.size() != b.cce_gap.size()) return "cce_gap count";
  if (a.cce_gap_bound.has_value() != b.cce_gap_bound.has_value()) return "cce_gap_bound";
  if (a.cce_gap_bound && (a.cce_gap_bound->gains != b.cce_gap_bound->gains ||
                          a.cce_gap_bound->mean_per_user != b.cce_gap_bound->mean_per_user ||
                          a.cce_gap_bound->standard_error != b.cce_gap_bound->standard_error))
    return "cce_gap_bound";
  for (std::size_t j = 0; j < a.cce_gap.size(); ++j)
    if (a.cce_gap[j].iteration != b.cce_gap[j].iteration ||
        a.cce_gap[j].sum_over_users != b.cce_gap[j].sum_over_users ||
        a.cce_gap[j].mean_per_user != b.cce_gap[j].mean_per_user ||
        a.cce_gap[j].max_per_user != b.cce_gap[j].max_per_user || a.cce_gap[j].method != b.cce_gap[j].method)
      return "cce_gap " + std::to_string(j);
  if (a.traces.size() != b.traces.size()) return "trace count";
  for (std::size_t j = 0; j < a.traces.size(); ++j)
    if (a.traces[j].probabilities != b.traces[j].probabilities ||
        a.traces[j].actions.size() != b.traces[j].actions.size())
      return "trace " + std::to_string(j);
  if (a.checkpoints != b.checkpoints) return "checkpoints";
  if (a.iterations != b.iterations || a.converged != b.converged || a.time_limit_reached != b.time_limit_reached)
    return "iterations or flags";
  if (a.algorithm != b.algorithm || a.solver != b.solver || a.variant != b.variant || a.schedule != b.schedule ||
      a.certificate != b.certificate)
    return "names";
  return "";
}

struct Saved {
  std::vector<std::byte> state;
  std::int64_t iteration = 0;
};

/// The solvers and variants that keep a journal, K = 30 with a checkpoint every 4 iterations.
std::vector<std::pair<std::string, StorageSolverOptions>> journaled_solvers() {
  std::vector<std::pair<std::string, StorageSolverOptions>> solvers;
  StorageSolverOptions o;
  o.fictitious_play.iterations = o.mirror_descent.iterations = o.no_regret.iterations = 30;
  o.fictitious_play.checkpoint_every = o.mirror_descent.checkpoint_every = o.no_regret.checkpoint_every = 4;
  o.fictitious_play.seed = 7;
  o.mirror_descent.learning_rate = 1;
  solvers.emplace_back("fp sampled", o);
  o.fictitious_play.variant = FictitiousPlayVariant::Expected;
  solvers.emplace_back("fp expected", o);
  o.fictitious_play.variant = FictitiousPlayVariant::Sampled;
  o.fictitious_play.averaging = FictitiousPlayAveraging::ReachWeighted;
  solvers.emplace_back("fp sampled reach-weighted", o);
  o.algorithm = StorageAlgorithm::MirrorDescent;
  solvers.emplace_back("omd", o);
  o.algorithm = StorageAlgorithm::NoRegret;
  solvers.emplace_back("cce", o);
  o.no_regret.averaging = CceAveraging::Uniform;
  o.no_regret.cce_gap_options.best_response = BestResponseClass::MarkovMdp;
  solvers.emplace_back("cce uniform markov", o);
  RelaxationBoundOptions bound;  // the CCE gap's bound: its per-path sums are in the state too
  bound.penalty = RelaxationPenalty::None;
  bound.paths = RelaxationPaths::Sample;
  bound.samples = 20;
  o.no_regret.cce_gap_bound = bound;
  solvers.emplace_back("cce with its bound", o);
  return solvers;
}

/// Learns with a journal whose every save is kept; the first save is due at once, so there is
/// at least one (the first checkpoint after 0).
std::vector<Saved> saved_states(const StorageSolver& solver, const StorageGame& game, StorageLearning* result) {
  std::vector<Saved> saved;
  StorageJournal journal;
  journal.save = [&](std::span<const std::byte> state, std::int64_t k, std::int64_t iterations) {
    EXPECT_EQ(iterations, 30);
    saved.push_back({std::vector<std::byte>(state.begin(), state.end()), k});
  };
  StorageCallbacks callbacks;
  callbacks.journal = &journal;
  *result = solver.learn(game, {}, callbacks);
  return saved;
}

StorageLearning resumed(const StorageSolver& solver, const StorageGame& game, std::vector<std::byte> state) {
  StorageJournal journal;
  journal.resume = std::move(state);
  StorageCallbacks callbacks;
  callbacks.journal = &journal;
  return solver.learn(game, {}, callbacks);
}

// Learning K iterations whole is learning to a checkpoint j, packing its state, and resuming
// from the bytes: bit-equal policy, beliefs, NashConv (CCE gap) points and traces, for every
// solver, on games with storage.
TEST(LearningJournal, AResumedRunEndsBitEqualToARunNeverStopped) {
  for (const char* file : {"scenarios/example3_3_users.toml", "scenarios/example5_2_users.toml"}) {
    const StorageGame game(load_scenario(testing::source_path(file)));
    for (const auto& [name, options] : journaled_solvers()) {
      SCOPED_TRACE(std::string(file) + " " + name);
      const auto solver = make_storage_solver(options);
      const StorageLearning whole_learning = solver->learn(game);
      StorageLearning journaled;
      const std::vector<Saved> saved = saved_states(*solver, game, &journaled);
      EXPECT_EQ(difference(journaled, whole_learning), "");  // saving changes nothing
      ASSERT_FALSE(saved.empty());
      EXPECT_EQ(saved.front().iteration, 4);
      for (const Saved& s : saved) {
        SCOPED_TRACE("resumed after iteration " + std::to_string(s.iteration));
        EXPECT_EQ(s.iteration % 4, 0);
        EXPECT_LT(s.iteration, 30);  // the last checkpoint is not saved
        EXPECT_EQ(difference(resumed(*solver, game, s.state), whole_learning), "");
      }
    }
  }
}

// A resumed run saves again, from where it resumed on, and a resume of a resume ends the same.
TEST(LearningJournal, AResumedRunKeepsItsJournalAndResumesAgain) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  const auto solver = make_storage_solver(journaled_solvers().front().second);
  const StorageLearning whole = solver->learn(game);
  StorageLearning first;
  const std::vector<Saved> saved = saved_states(*solver, game, &first);
  std::vector<Saved> again;
  StorageJournal journal;
  journal.resume = saved.front().state;
  journal.save = [&](std::span<const std::byte> state, std::int64_t k, std::int64_t) {
    again.push_back({std::vector<std::byte>(state.begin(), state.end()), k});
  };
  StorageCallbacks callbacks;
  callbacks.journal = &journal;
  EXPECT_EQ(difference(solver->learn(game, {}, callbacks), whole), "");
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again.front().iteration, 8);
  EXPECT_EQ(difference(resumed(*solver, game, again.front().state), whole), "");
}

std::string resume_error(const StorageSolver& solver, const StorageGame& game, std::vector<std::byte> state) {
  try {
    resumed(solver, game, std::move(state));
  } catch (const InternalError& e) {
    return std::string("internal error: ") + e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// A state of another solver, another K, another game or cut short is refused naming `resume`.
TEST(LearningJournal, RefusesAStateOfAnotherRunOrDamaged) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  const StorageGame other(load_scenario(testing::source_path("scenarios/example5_2_users.toml")));
  const auto solvers = journaled_solvers();
  StorageLearning ignored;
  const auto fp = make_storage_solver(solvers[0].second), omd = make_storage_solver(solvers[3].second);
  const std::vector<std::byte> state = saved_states(*fp, game, &ignored).front().state;
  EXPECT_NE(resume_error(*omd, game, state).find("not one of this solver"), std::string::npos);
  StorageSolverOptions longer = solvers[0].second;
  longer.fictitious_play.iterations = 31;
  EXPECT_NE(resume_error(*make_storage_solver(longer), game, state).find("of another run"), std::string::npos);
  EXPECT_NE(resume_error(*fp, other, state).find("of another run"), std::string::npos);
  std::vector<std::byte> cut(state.begin(), state.end() - 3);
  EXPECT_NE(resume_error(*fp, game, cut).find("the journal is damaged"), std::string::npos);
  std::vector<std::byte> longer_state = state;
  longer_state.push_back(std::byte{0});
  EXPECT_NE(resume_error(*fp, game, longer_state).find("the journal is damaged"), std::string::npos);
}

// The journal's memory in a run's estimate: one packed state at each save (the policy, the
// beliefs and the solver's own numbers), and the state a run resumes from; none without a journal.
TEST(LearningJournal, ItsMemoryIsTheStateItPacksAndTheOneItResumes) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  const long double state =
      (static_cast<long double>(game.probabilities()) +
       static_cast<long double>(game.classes()) * game.stages() * game.levels() + 7) *
      sizeof(double);
  EXPECT_EQ(LearningJournal(nullptr, 1, game, StorageAlgorithm::FictitiousPlay, 10).memory(7), 0);
  StorageJournal journal;
  EXPECT_EQ(LearningJournal(&journal, 1, game, StorageAlgorithm::FictitiousPlay, 10).memory(7), 0);
  journal.save = [](std::span<const std::byte>, std::int64_t, std::int64_t) {};
  EXPECT_EQ(LearningJournal(&journal, 1, game, StorageAlgorithm::FictitiousPlay, 10).memory(7), state);
  journal.resume.resize(1000);
  EXPECT_EQ(LearningJournal(&journal, 1, game, StorageAlgorithm::FictitiousPlay, 10).memory(7), state + 1000);
}

}  // namespace
}  // namespace smg
