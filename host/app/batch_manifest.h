// clshade — the batch manifest (issue 5): which scenes to render into which files.
//
//   {"jobs": [{"scene": "a.json", "output": "a.png"},
//             {"scene": "b.json", "output": "walk/walk_####.png", "width": 256, "height": 256,
//              "exposure": 0.5,
//              "frames": {"count": 24, "camera_path": [{"t": 0, "position": [..], "look_at": [..]},
//                                                      {"t": 1, "position": [..], "look_at":
//                                                      [..]}]}}]}
//
// Scene paths resolve against the manifest's folder; outputs against the output folder DIR and
// must stay inside it (no absolute paths, no `..`). A frames job's output holds one run of `#`,
// replaced by the zero-padded frame number (0-based; wider numbers are not cut). Every problem is
// an InputError naming the key path (`jobs[3].frames.count`), raised before anything renders.
#pragma once

#include <string>
#include <vector>

#include "host/app/camera_path.h"

namespace clshade {

struct BatchJob {
    std::string scene_name;     // as the manifest writes it
    std::string scene;          // resolved against the manifest's folder
    int width = 0, height = 0;  // 0: the scene's own
    float exposure = 0.0f;
    int frame_count = 0;  // 0: a single image with the scene's camera
    std::vector<CameraKey> camera_path;
};

// One image of the flattened batch. `index` is its position in the list of every output of the
// manifest (jobs in order, frames in order within a job): what --shard splits on.
struct BatchOutput {
    size_t index = 0;
    size_t job = 0;
    int frame = -1;      // -1 for a single-image job
    std::string output;  // relative to DIR, normalised (`a/b.png`)
    bool has_pose = false;
    CameraPose pose;  // the frame's camera (frames jobs)
};

struct BatchManifest {
    std::string path;
    std::vector<BatchJob> jobs;
    std::vector<BatchOutput> outputs;
};

// Limits (what a manifest may ask for): frames per job, and images in all (every output is held
// in memory while the batch runs: a few hundred bytes each; found by fuzz/manifest_fuzzer).
constexpr int kMaxFramesPerJob = 1000000;
constexpr size_t kMaxOutputs = 1000000;

// Reads, checks and flattens a manifest. Throws InputError(path, key path, what).
BatchManifest read_manifest(const std::string& path);

// `pattern` with its run of '#' replaced by `frame`, zero-padded to the run's length.
std::string expand_frame_pattern(const std::string& pattern, int frame);

}  // namespace clshade
