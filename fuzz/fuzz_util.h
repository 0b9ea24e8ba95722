// clshade — what the libFuzzer targets of fuzz/ share (docs/reliability.md, "Fuzzing").
//
// The readers open files by path, so each input is written to a file in a scratch folder made at
// start-up (in /dev/shm when there is one: no disk traffic per input) and read from there; the
// files an input may name (an MTL library, an OBJ, an environment image) sit beside it.
//
// The verdict of one input: returning normally or throwing clshade::InputError (the clean
// "bad input, exit 2" of SPEC §5) is expected. Anything else is a finding, reported by abort()
// so that libFuzzer saves the input: another exception type, an InputError that is not one line
// or that names no file, a result that breaks the reader's documented promises (checked per
// target), and of course crashes, sanitizer reports, leaks (-detect_leaks), hangs (-timeout) and
// runaway memory (-rss_limit_mb).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "common/errors.h"

namespace clshade::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
    std::fprintf(stderr, "\n==clshade-fuzz== FINDING: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

inline void check(bool ok, const std::string& what) {
    if (!ok) finding(what);
}

// A scratch folder for this process, removed at exit.
inline const std::string& scratch_dir() {
    static const std::string dir = [] {
        std::string base = "/dev/shm";
        if (::access(base.c_str(), W_OK) != 0) {
            const char* t = std::getenv("TMPDIR");
            base = (t && *t) ? t : "/tmp";
        }
        std::string tmpl = base + "/clshade-fuzz-XXXXXX";
        if (!::mkdtemp(tmpl.data())) finding("cannot make a scratch folder under " + base);
        static std::string keep;
        keep = tmpl;
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(keep, ec);
        });
        return tmpl;
    }();
    return dir;
}

// Does the input name another process's scratch folder? libFuzzer learns this process's
// folder name from its string compares and puts it into inputs as a file name (`mtllib /dev/
// shm/clshade-fuzz-…/in.obj`); with two processes on one corpus (docs/reliability.md), the other
// process's inputs then name a file that its owner rewrites between this process's reads, and
// the readers' agreement checks fail on a file that changed, not on a reader. Such inputs are
// skipped (stop 25's long run, finding 5).
inline bool names_another_scratch(const std::uint8_t* data, size_t size) {
    static const std::string prefix = "clshade-fuzz-";
    const std::string own = std::filesystem::path(scratch_dir()).filename().string();
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    for (size_t at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at + 1))
        if (text.compare(at, own.size(), own) != 0) return true;
    return false;
}

// Writes bytes to scratch_dir()/name and returns the path.
inline std::string write_file(const std::string& name, const void* data, size_t size) {
    const std::string path = scratch_dir() + "/" + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) finding("cannot write " + path);
    return path;
}
inline std::string write_file(const std::string& name, const std::string& text) {
    return write_file(name, text.data(), text.size());
}

// What one call of a reader did: "" when it returned, else its InputError's message.
struct Outcome {
    bool ok = true;
    std::string error;
};

// Runs f; an InputError is the expected refusal (its message must be one line naming a file),
// anything else thrown is a finding.
template <typename F>
Outcome expect_clean(const char* reader, F&& f) {
    Outcome o;
    try {
        f();
    } catch (const InputError& e) {
        o.ok = false;
        o.error = e.what();
        check(!e.file().empty(), std::string(reader) + ": InputError names no file: " + o.error);
        check(o.error.find_first_of("\n\r") == std::string::npos,
              std::string(reader) + ": InputError is not one line: " + o.error);
    } catch (const std::exception& e) {
        finding(std::string(reader) + ": not an InputError: " + e.what());
    } catch (...) {
        finding(std::string(reader) + ": threw something that is not a std::exception");
    }
    return o;
}

}  // namespace clshade::fuzz
