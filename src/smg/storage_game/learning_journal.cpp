#include "smg/storage_game/learning_journal.hpp"

#include <fmt/format.h>

#include "smg/storage_game/result_packets.hpp"
#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

LearningJournal::LearningJournal(const StorageJournal* journal, std::uint64_t format, const StorageGame& game,
                                 StorageAlgorithm algorithm, std::int64_t iterations)
    : journal_(journal),
      format_(format),
      algorithm_(algorithm),
      iterations_(iterations),
      classes_(game.classes()),
      stage_games_(static_cast<std::uint64_t>(game.stages()) * static_cast<std::uint64_t>(game.levels())),
      probabilities_(game.probabilities()) {}

long double LearningJournal::memory(long double solver_doubles) const {
  if (!journal_) return 0;
  const long double state = (static_cast<long double>(probabilities_) +
                             static_cast<long double>(classes_) * static_cast<long double>(stage_games_) +
                             solver_doubles) *
                            sizeof(double);
  return static_cast<long double>(journal_->resume.size()) + (journal_->save ? state : 0);
}

bool LearningJournal::resuming() const { return journal_ && !journal_->resume.empty(); }

LearningJournalPosition LearningJournal::resume(StorageLearning& learning,
                                                const std::function<void(PacketReader&)>& body) const {
  SMG_CHECK(resuming(), "a learning run resumed without a saved state");
  if (processes().size() > 1)
    throw Error("resume", fmt::format("a run of {} processes cannot resume a journal (each held its own classes); "
                                      "resume it as one process, without mpirun",
                                      processes().size()));
  LearningJournalPosition at;
  try {
    PacketReader in(journal_->resume);
    std::uint64_t format = 0, classes = 0, stage_games = 0, probabilities = 0;
    StorageAlgorithm algorithm{};
    std::int64_t iterations = 0;
    in.get(format);
    if (format != format_)
      throw Error("resume", "the journal is not one of this solver and version of smg; start the run again");
    in.get(algorithm), in.get(iterations), in.get(classes), in.get(stage_games), in.get(probabilities);
    if (algorithm != algorithm_ || iterations != iterations_ || classes != classes_ || stage_games != stage_games_ ||
        probabilities != probabilities_)
      throw Error("resume", fmt::format("the journal is of another run ({} {} iterations on {} classes, {} action "
                                        "probabilities; this run: {} {} iterations on {} classes, {}); resume with "
                                        "the scenario and options it was started with",
                                        kStorageAlgorithms.name(algorithm), iterations, classes, probabilities,
                                        kStorageAlgorithms.name(algorithm_), iterations_, classes_, probabilities_));
    in.get(at.iteration), in.get(at.next_checkpoint);
    unpack(in, learning);
    body(in);
    SMG_CHECK(in.done() && at.iteration >= 0 && at.iteration < iterations_ &&
                  at.next_checkpoint <= learning.checkpoints.size(),
              "a learning journal at iteration {} read with bytes left", at.iteration);
  } catch (const InternalError&) {  // a packet cut short or altered
    throw Error("resume", "the journal is damaged (its state ends early or does not add up); start the run again");
  }
  return at;
}

void LearningJournal::checkpoint(std::int64_t k, std::size_t next_checkpoint, const StorageLearning& learning,
                                 const std::function<void(PacketWriter&)>& body) {
  if (!journal_ || !journal_->save || processes().size() > 1 || k >= iterations_ || !throttle_.due()) return;
  throttle_.save([&] {
    PacketWriter out;
    out.put(format_), out.put(algorithm_), out.put(iterations_), out.put(classes_), out.put(stage_games_);
    out.put(probabilities_), out.put(k), out.put(next_checkpoint);
    pack(out, learning);
    body(out);
    journal_->save(out.bytes(), k, iterations_);
  });
}

}  // namespace smg
