#include "host/app/progress.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace clshade {

namespace {
constexpr int kBarWidth = 28;
constexpr double kRedrawSeconds = 0.1;  // at most ten redraws a second, whatever the frame rate
}  // namespace

Progress::Progress(std::ostream& out, Mode mode, size_t total_outputs, size_t total_jobs)
    : out_(out),
      mode_(mode),
      total_outputs_(total_outputs),
      total_jobs_(total_jobs),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
    if (mode_ == Mode::Bar) draw();
}

std::string Progress::clock_text(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0) return "--:--";
    long long s = std::llround(seconds);
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
    return buf;
}

void Progress::output_done(const std::string& output, const std::string& status, double seconds,
                           bool job_finished, bool rendered) {
    ++outputs_done_;
    if (job_finished) ++jobs_done_;
    if (rendered) ++rendered_;
    if (mode_ == Mode::Lines) {
        out_ << "clshade batch: [" << outputs_done_ << "/" << total_outputs_ << "] " << output
             << " " << status;
        if (status != "skipped")
            out_ << " (" << std::fixed << std::setprecision(2) << seconds << " s)";
        out_ << "\n" << std::flush;
    } else if (mode_ == Mode::Bar) {
        const auto now = std::chrono::steady_clock::now();
        if (outputs_done_ == total_outputs_ ||
            std::chrono::duration<double>(now - last_draw_).count() >= kRedrawSeconds)
            draw();
    }
}

void Progress::draw() {
    const auto now = std::chrono::steady_clock::now();
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double fps = elapsed > 0 ? rendered_ / elapsed : 0.0;
    const size_t left = total_outputs_ - outputs_done_;
    // ETA from the rate of everything done so far (skipped outputs cost ~nothing, so they are
    // counted at the measured rate of all outputs, not of the rendered ones).
    const double per_output = outputs_done_ > 0 ? elapsed / outputs_done_ : NAN;
    const double frac = total_outputs_ ? static_cast<double>(outputs_done_) / total_outputs_ : 1.0;
    const int filled = static_cast<int>(frac * kBarWidth);
    std::ostringstream line;
    line << "\r[" << std::string(static_cast<size_t>(filled), '#')
         << std::string(static_cast<size_t>(kBarWidth - filled), '.') << "] jobs " << jobs_done_
         << "/" << total_jobs_ << "  frames " << outputs_done_ << "/" << total_outputs_ << "  "
         << std::fixed << std::setprecision(1) << fps << " frames/s  ETA "
         << (left == 0 ? "0:00" : clock_text(per_output * static_cast<double>(left))) << "\x1b[K";
    out_ << line.str() << std::flush;
    drawn_ = true;
}

void Progress::clear_line() {
    if (mode_ == Mode::Bar && drawn_) out_ << "\r\x1b[K" << std::flush;
}

void Progress::finish() {
    if (mode_ == Mode::Bar && drawn_) {
        draw();
        out_ << "\n" << std::flush;
    }
}

}  // namespace clshade
