#pragma once
// SIGINT, SIGTERM, SIGHUP and SIGQUIT: the run stops with a message on stderr and exit status
// 128 + signal, after removing its temporary outputs (results/atomic_file), so that no partial
// output is left and an earlier --out directory stays as it was. Under mpirun only rank 0 says
// so (every process is signalled).

#include <signal.h>
#include <sys/types.h>

#include <string>

namespace smg::cli {

/// The signals that stop a run cleanly.
inline constexpr int kHandledSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

/// Blocks these signals in this thread (and so in every thread started after it) and
/// starts the thread that waits for them. Call first in main, before any other thread exists.
void handle_interrupts();

/// A line said after the interrupt's message (e.g. where a journal keeps the finished work and
/// how to resume); "" for none.
void set_interrupt_note(std::string note);

/// While a child process runs (smg report's plotting script), an interrupt is passed on to
/// it before smg exits; 0: none.
void set_child_process(pid_t child);

}  // namespace smg::cli
