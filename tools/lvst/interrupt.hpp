#pragma once
// Ctrl-C (SIGINT), SIGTERM and SIGHUP stop a run cleanly instead of killing it mid-write. The
// handler only records the signal; the progress sink every command reports to (make_progress)
// throws Interrupted at its next begin() or update(), so the run unwinds through the writers'
// clean-up (their temporary names removed, an existing output left as it was) and main exits
// with 128 + the signal number, as a shell reports a process killed by it. A second signal
// ends the process at once (the handler restores the default action).
namespace lvst::tool {

// Not a std::exception, so that no handler of errors mistakes it for one and reports it as
// bad input; catch (...) clean-ups still run.
struct Interrupted {
    int signal = 0;
};

void install_interrupt_handlers();
// Back to the default actions, for commands with nothing to clean up that wait on a window
// (lvst view), where a signal must end the process at once.
void restore_default_signal_actions();
// The signal received, or 0.
int pending_interrupt();
// Throws Interrupted when a signal was received.
void throw_if_interrupted();

}  // namespace lvst::tool
