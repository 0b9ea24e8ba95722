// clshade — stopping cleanly on SIGINT, SIGTERM and SIGHUP (docs/limits.md, "Interrupted").
//
// The commands that write images (render, batch) install handlers that only record the signal.
// The frame shader checks between bands and the batch between outputs; the check throws
// Interrupted, which unwinds like any error: the temporary being written is removed, the batch
// report is written, and main prints one line and then dies of the same signal (handler reset,
// signal raised again), so that a calling shell, Slurm or GNU parallel sees a job that was
// interrupted, not one that succeeded or failed on its input. A second signal, while the first
// is still being handled, kills at once (SA_RESETHAND): what it leaves is cleaned up by the next
// run (common/files.h, remove_stale_temporaries).
#pragma once

#include <stdexcept>
#include <string>

namespace clshade {

class Interrupted : public std::runtime_error {
public:
    explicit Interrupted(int signal);
    int signal() const { return signal_; }

private:
    int signal_;
};

// Records SIGINT, SIGTERM and SIGHUP from now on instead of dying at once.
void install_interrupt_handlers();
// The signal recorded (SIGINT, ...), or 0.
int interrupt_signal();
// Throws Interrupted when a signal was recorded.
void throw_if_interrupted();
// "SIGINT", "SIGTERM", "SIGHUP", or "signal N".
std::string signal_name(int signal);
// Restores the signal's default action and raises it: the process ends as if it had not caught it.
[[noreturn]] void die_of_signal(int signal);

}  // namespace clshade
