#include <lvst/io/progress.hpp>

#include <unistd.h>
#include <cstdio>

namespace lvst {

StderrProgress::StderrProgress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

void StderrProgress::begin(std::string_view stage, double total) {
    std::lock_guard lock(mutex_);
    stage_ = stage;
    total_ = total > 0 ? total : 1.0;
    start_ = last_print_ = Clock::now();
    // A log gets one line when a stage starts, so that a long stage is visible at once.
    if (!quiet_ && !tty_) {
        std::fprintf(stderr, "%s: started\n", stage_.c_str());
        std::fflush(stderr);
    }
}

void StderrProgress::update(double done) {
    if (quiet_) return;
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    const double fraction = done / total_;
    // On a terminal: redraw one line at most 5 times a second. In a log: a line every 10 s
    // (a stage shorter than that shows only its start and its end).
    if (now - last_print_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::seconds(10)))
        return;
    last_print_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = fraction > 1e-6 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "%s%s: %3.0f%% (%.1f s, eta %.1f s)%s", tty_ ? "\r" : "", stage_.c_str(),
                 100.0 * fraction, elapsed, eta, tty_ ? "   " : "\n");
    std::fflush(stderr);
}

void StderrProgress::end(std::string_view summary) {
    if (quiet_) return;
    std::lock_guard lock(mutex_);
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (summary.empty())
        std::fprintf(stderr, "%s%s: done in %.2f s\n", tty_ ? "\r" : "", stage_.c_str(), elapsed);
    else
        std::fprintf(stderr, "%s%s: %.*s\n", tty_ ? "\r" : "", stage_.c_str(),
                     static_cast<int>(summary.size()), summary.data());
}

void StderrProgress::note(std::string_view line) {
    if (quiet_) return;
    std::lock_guard lock(mutex_);
    std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
}

}  // namespace lvst
