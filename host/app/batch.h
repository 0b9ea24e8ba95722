// clshade — `clshade batch MANIFEST -o DIR` (issue 5): many scenes and camera-path frames in one
// process, on one OpenCL context with each program built once.
//
// The pipeline: a loader thread walks this run's outputs in manifest order, loads each scene
// (whole scenes are cached by resolved path + size overrides, and dropped after the last output
// that needs them; below them one AssetCache for the whole batch reads each OBJ, MTL and
// environment image that several scene files name once), sets the frame's camera and
// rasterizes, then hands the ready job to a bounded queue; the calling thread shades, writes
// (atomically), optionally validates, and reports, in the same order. One producer and one
// consumer over a FIFO: the output does not depend on timing, and every image is bit-identical
// to `clshade render` of the same scene and camera.
//
// A job that fails (bad scene, missing file, a write error) is reported and the rest go on; the
// exit status is then 1. Manifest errors are InputErrors raised before anything renders (exit 2).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

namespace clshade {

struct BatchOptions {
    std::string manifest;
    std::string out_dir;
    std::string shard;           // "i/n": only outputs whose global index mod n is i; empty: all
    bool skip_existing = false;  // an output file that exists is complete (atomic writes): skip it
    bool validate = false;       // what `clshade validate` does, per output: SPEC §6 metrics,
                                 // approximations, pass/fail at rel_tol
    double rel_tol = 1e-3;       // --rel-tol, as for validate
    bool quiet = false;          // no progress and no summary on `out`
    bool terminal = false;  // `out` is a terminal: a redrawn bar instead of one line per output
    int device = -1;
    size_t queue_depth = 2;  // ready jobs waiting for the shader (bounds memory)
};

struct Shard {
    size_t index = 0, count = 1;
};
// "i/n" with 0 <= i < n. Throws InputError("--shard", "", ...).
Shard parse_shard(const std::string& text);

// The report's file name in DIR: batch-report.json, or batch-report.shard-I-of-N.json when the
// run is one shard of several (so shards writing into one shared folder do not overwrite it).
std::string batch_report_name(const Shard& shard);

// Returns 0 when every output of this run is ok or skipped, 1 when any failed (or, with
// validate, failed validation). Throws InputError for a bad manifest or option.
int cmd_batch(const BatchOptions& o, std::ostream& out, std::ostream& err);

}  // namespace clshade
