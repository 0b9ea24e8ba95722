// clshade — file helpers shared by every writer: lower-case extensions and atomic writes.
//
// Every file clshade writes (images, reports, the batch report, the program-binary cache)
// appears whole or not at all (SPEC §4): it is written to a temporary name beside its target,
//   .<stem>.clshade-tmp-<pid>-<n><ext>
// (same folder, so the rename cannot cross file systems; same extension, so format-by-extension
// writers such as OpenImageIO still pick the right format), then renamed over the target.
#pragma once

#include <functional>
#include <string>

namespace clshade {

// ".exr" for "a/B.EXR"; empty when there is none.
std::string lower_extension(const std::string& path);

// The temporary name beside `path` that this process uses for its next atomic write.
std::string temp_path_beside(const std::string& path);

// Calls write(tmp) to produce the file under a temporary name, then renames it over `path`.
// If write throws, or the rename fails, the temporary is removed, `path` is left as it was, and
// the error propagates (a failed rename: InputError naming `path`, with `what` as its subject).
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write,
                      const std::string& what = "cannot write");

// When `filename` (no folder) is one of clshade's temporaries — temp_path_beside's pattern, or
// round 1's ".<stem>.clshade-tmp-<pid><ext>" — sets `pid` to the process that made it.
bool parse_temp_name(const std::string& filename, long& pid);

// A kill (SIGKILL, an out-of-memory kill, a lost node) leaves the temporary that was being written.
// Removes, under `dir` (its subfolders too when `recursive`), the temporaries of clshade processes
// that are gone: only files named by the pattern above, only regular files (no symbolic links
// followed), never this process's own, and never one whose process still runs (kill(pid, 0)
// succeeds: another shard writing into the same folder; a reused pid only delays the clean-up).
// With `target` set, only the temporaries of that file (same folder, stem and extension).
// Returns how many it removed; a folder that does not exist removes nothing.
size_t remove_stale_temporaries(const std::string& dir, bool recursive,
                                const std::string& target = "");

// Why files cannot be written into the folder `dir` now ("No space left on device", "Read-only
// file system", "Permission denied", ...), or "" when they can: creates one of this process's
// temporaries there, writes 64 KiB into it and removes it. Tells a failed write that any file
// would fail (the folder or its file system) from one that only this file fails.
std::string folder_write_problem(const std::string& dir);

// write_atomically for a text or binary blob. Throws InputError naming `path` on failure.
void write_file_atomically(const std::string& path, const std::string& bytes,
                           const std::string& what = "cannot write");

}  // namespace clshade
