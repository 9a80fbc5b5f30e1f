#pragma once
// Progress reporting is passed in, never global: libraries call a Progress, tools decide where
// it goes. StderrProgress prints a throttled single line with percentage and ETA.
#include <chrono>
#include <mutex>
#include <string>
#include <string_view>

namespace lvst {

class Progress {
public:
    virtual ~Progress() = default;
    // Start a stage of known size (items, samples, images...).
    virtual void begin(std::string_view stage, double total) = 0;
    // Absolute amount done in the current stage. May be called from any thread.
    virtual void update(double done) = 0;
    // The current stage is finished; `summary` (may be empty) is printed on its own line.
    virtual void end(std::string_view summary = {}) = 0;
    // A free-form informational line.
    virtual void note(std::string_view line) = 0;
};

// Does nothing: for tests and library callers that want silence.
class NullProgress final : public Progress {
public:
    void begin(std::string_view, double) override {}
    void update(double) override {}
    void end(std::string_view = {}) override {}
    void note(std::string_view) override {}
};

// Writes "stage: 42% (eta 12 s)" to stderr: on a terminal one line redrawn with '\r' at most
// five times a second; into a log (stderr not a terminal) a line when a stage starts, one every
// 10 s while it runs and one at its end, so a whole demo logs tens of lines, not thousands.
class StderrProgress final : public Progress {
public:
    explicit StderrProgress(bool quiet = false);
    void begin(std::string_view stage, double total) override;
    void update(double done) override;
    void end(std::string_view summary = {}) override;
    void note(std::string_view line) override;

private:
    using Clock = std::chrono::steady_clock;
    std::mutex mutex_;
    bool quiet_ = false;
    bool tty_ = false;
    std::string stage_;
    double total_ = 1.0;
    Clock::time_point start_{};
    Clock::time_point last_print_{};
};

}  // namespace lvst
