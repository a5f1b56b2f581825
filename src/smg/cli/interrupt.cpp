#include "smg/cli/interrupt.hpp"

#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "smg/results/atomic_file.hpp"
#include "smg/util/process_group.hpp"

namespace smg::cli {
namespace {
std::atomic<pid_t> child_process{0};
std::mutex note_mutex;
std::string interrupt_note;  // guarded by note_mutex
}  // namespace

void set_child_process(pid_t child) { child_process = child; }

void set_interrupt_note(std::string note) {
  const std::lock_guard<std::mutex> lock(note_mutex);
  interrupt_note = std::move(note);
}

void handle_interrupts() {
  sigset_t signals;
  sigemptyset(&signals);
  // SIGHUP: the terminal or ssh session closed; SIGQUIT: Ctrl-\; SIGXCPU: `ulimit -t`; SIGUSR1:
  // a batch system's warning. Each would otherwise end the run silently and leave its temporary
  // output behind.
  for (const int s : kHandledSignals) sigaddset(&signals, s);
  if (pthread_sigmask(SIG_BLOCK, &signals, nullptr) != 0) return;  // then the default action applies
  // A signal arrives here, in an ordinary thread, so cleaning up is not limited to
  // async-signal-safe calls.
  std::thread([signals] {
    int signal = 0;
    while (sigwait(&signals, &signal) != 0) {
    }
    if (const pid_t child = child_process; child > 0) kill(child, signal);
    remove_temporary_outputs();
    // Under mpirun every process gets the signal (from the user, or from MPI_Abort when another
    // process failed and has said why): rank 0 alone says it, as it says the progress.
    if (processes().root()) {
      fmt::print(stderr, "\nsmg: interrupted by SIG{}; stopped, unfinished output removed\n", sigabbrev_np(signal));
      const std::lock_guard<std::mutex> lock(note_mutex);
      if (!interrupt_note.empty()) fmt::print(stderr, "smg: {}\n", interrupt_note);
    }
    std::fflush(stderr);
    _exit(128 + signal);
  }).detach();
}

}  // namespace smg::cli
