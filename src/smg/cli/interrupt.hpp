#pragma once
// Every signal whose default action ends the process and that is no fault of its own (SIGINT,
// SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ): the run stops
// with a message on stderr and exit status 128 + signal, after removing its temporary outputs
// (results/atomic_file), so that no partial output is left and an earlier --out directory stays
// as it was. Under mpirun only rank 0 says so (every process is signalled).
// SIGPIPE and SIGXFSZ raised by a write of smg itself (a closed pipe, `ulimit -f`) stay blocked
// and pending: the write fails with EPIPE or EFBIG instead, which is an error of that write
// (the output file's, or stdout's in main), with its cleanup.

#include <signal.h>
#include <sys/types.h>

#include <string>

namespace smg::cli {

/// The signals that stop a run cleanly.
/// Issue 25.4: each of the others (SIGPIPE, SIGXCPU of `ulimit -t`, SIGXFSZ of `ulimit -f`,
/// SIGALRM, SIGUSR1 of a batch system's warning before its time limit, SIGUSR2) ended the run
/// silently and left the hidden temporary directory of --out behind.
inline constexpr int kHandledSignals[] = {SIGINT,  SIGTERM, SIGHUP,  SIGQUIT, SIGPIPE,
                                          SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ};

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
