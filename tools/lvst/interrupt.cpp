#include "interrupt.hpp"

#include <signal.h>

#include <atomic>

namespace lvst::tool {

namespace {

std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch lock-free atomics");

extern "C" void on_signal(int sig) {
    received.store(sig, std::memory_order_relaxed);
    ::signal(sig, SIG_DFL);  // async-signal-safe; the next one ends the process
}

}  // namespace

void install_interrupt_handlers() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction action {};
        action.sa_handler = on_signal;
        sigemptyset(&action.sa_mask);
        action.sa_flags = SA_RESTART;  // reads and writes in progress carry on
        ::sigaction(sig, &action, nullptr);
    }
}

void restore_default_signal_actions() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);
}

int pending_interrupt() { return received.load(std::memory_order_relaxed); }

void throw_if_interrupted() {
    if (const int sig = pending_interrupt(); sig != 0) throw Interrupted{sig};
}

}  // namespace lvst::tool
