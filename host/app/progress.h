// clshade — batch progress: a redrawn bar on a terminal, one plain line per output otherwise.
#pragma once

#include <chrono>
#include <iosfwd>
#include <string>

namespace clshade {

class Progress {
public:
    enum class Mode { None, Lines, Bar };

    // total_outputs / total_jobs: what this run will go through (after --shard).
    Progress(std::ostream& out, Mode mode, size_t total_outputs, size_t total_jobs);

    // One output finished: `status` is "ok", "failed" or "skipped"; `job_finished` when it was
    // its job's last output in this run; `rendered` when it was shaded (counts for frames/s).
    void output_done(const std::string& output, const std::string& status, double seconds,
                     bool job_finished, bool rendered);
    // Before another line goes to the same terminal (an error on stderr): clears the bar's line;
    // the next update redraws it.
    void clear_line();
    // Ends the bar's line.
    void finish();

    // "1:05" or "1:02:03".
    static std::string clock_text(double seconds);

private:
    void draw();

    std::ostream& out_;
    Mode mode_;
    size_t total_outputs_, total_jobs_;
    size_t outputs_done_ = 0, jobs_done_ = 0, rendered_ = 0;
    std::chrono::steady_clock::time_point start_, last_draw_;
    bool drawn_ = false;
};

}  // namespace clshade
