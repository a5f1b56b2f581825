#include "smg/util/process_group.hpp"

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {
namespace {

class SingleProcess final : public ProcessGroup {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                  std::span<double> all) const override {
    SMG_CHECK(counts.size() == 1 && counts[0] == mine.size() && all.size() == mine.size(),
              "all_gather of {} numbers into {} in a group of one", mine.size(), all.size());
    if (mine.data() != all.data()) std::copy(mine.begin(), mine.end(), all.begin());
  }
  [[noreturn]] void abort(int code) const override { std::exit(code); }
  void sum(std::span<std::int64_t>) const override {}
  void max(std::span<std::int64_t>) const override {}
  void gather_to_root(std::span<const std::byte> mine, std::span<const std::size_t> counts,
                      std::span<std::byte> all) const override {
    SMG_CHECK(counts.size() == 1 && counts[0] == mine.size() && all.size() == mine.size(),
              "gather_to_root of {} bytes into {} in a group of one", mine.size(), all.size());
    if (mine.data() != all.data()) std::copy(mine.begin(), mine.end(), all.begin());
  }
};

std::unique_ptr<ProcessGroup>& installed() {
  static std::unique_ptr<ProcessGroup> group;
  return group;
}

bool apart = false;  // a ProcessesApart lives

thread_local const ProcessGroup* on_this_thread = nullptr;  // a ProcessesOnThisThread's

}  // namespace

const ProcessGroup& one_process() {
  static const SingleProcess one;
  return one;
}

const ProcessGroup& processes() {
  if (on_this_thread) return *on_this_thread;
  const std::unique_ptr<ProcessGroup>& group = installed();
  if (group && !apart) return *group;
  return one_process();
}

void in_rank_order(const ProcessGroup& group, std::span<double> data,
                   const std::function<void(std::span<double>)>& step) {
  if (group.size() == 1) return step(data);
  std::vector<std::size_t> counts(static_cast<std::size_t>(group.size()), 0);
  std::vector<double> mine;
  for (int r = 0; r < group.size(); ++r) {
    if (r == group.rank()) {
      step(data);
      mine.assign(data.begin(), data.end());
    } else {
      mine.clear();
    }
    counts[static_cast<std::size_t>(r)] = data.size();
    group.all_gather(mine, counts, data);
    counts[static_cast<std::size_t>(r)] = 0;
  }
}

ProcessesOnThisThread::ProcessesOnThisThread(const ProcessGroup& group) : was_(on_this_thread) {
  on_this_thread = &group;
}
ProcessesOnThisThread::~ProcessesOnThisThread() { on_this_thread = was_; }

ProcessesApart::ProcessesApart() : was_apart_(apart) { apart = true; }
ProcessesApart::~ProcessesApart() { apart = was_apart_; }

void use_processes(std::unique_ptr<ProcessGroup> group) { installed() = std::move(group); }

}  // namespace smg
