#include "common/files.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "common/errors.h"

namespace clshade {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

std::string temp_path_beside(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    const std::string name = "." + p.stem().string() + ".clshade-tmp-" +
                             std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                             p.extension().string();
    return (p.parent_path() / name).string();
}

bool parse_temp_name(const std::string& filename, long& pid) {
    // ".<stem>.clshade-tmp-<pid>[-<n>][<ext>]"
    if (filename.size() < 2 || filename[0] != '.') return false;
    const std::string tag = ".clshade-tmp-";
    const size_t at = filename.rfind(tag);
    if (at == std::string::npos || at == 0) return false;
    size_t i = at + tag.size(), digits = 0;
    long value = 0;
    while (i < filename.size() && std::isdigit(static_cast<unsigned char>(filename[i])) &&
           digits < 18) {
        value = value * 10 + (filename[i] - '0');
        ++i, ++digits;
    }
    if (digits == 0 || value <= 0) return false;
    if (i < filename.size() && filename[i] == '-') {  // the per-process counter
        size_t n = 0;
        for (++i; i < filename.size() && std::isdigit(static_cast<unsigned char>(filename[i])); ++i)
            ++n;
        if (n == 0) return false;
    }
    if (i < filename.size() && filename[i] != '.') return false;  // then only the extension
    if (filename.find('/', at) != std::string::npos) return false;
    pid = value;
    return true;
}

namespace {

bool process_alive(long pid) {
    if (pid == static_cast<long>(::getpid())) return true;
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

size_t remove_stale_temporaries(const std::string& dir, bool recursive, const std::string& target) {
    std::error_code ec;
    if (dir.empty() || !fs::is_directory(dir, ec)) return 0;
    std::string want_prefix, want_ext;
    if (!target.empty()) {
        const fs::path t(target);
        want_prefix = "." + t.stem().string() + ".clshade-tmp-";
        want_ext = t.extension().string();
    }
    size_t removed = 0;
    auto consider = [&](const fs::directory_entry& e) {
        std::error_code ec2;
        if (e.symlink_status(ec2).type() != fs::file_type::regular) return;
        const std::string name = e.path().filename().string();
        long pid = 0;
        if (!parse_temp_name(name, pid)) return;
        if (!target.empty() &&
            (name.rfind(want_prefix, 0) != 0 || e.path().extension().string() != want_ext))
            return;
        if (process_alive(pid)) return;
        if (fs::remove(e.path(), ec2)) ++removed;
    };
    if (recursive) {
        for (auto it = fs::recursive_directory_iterator(
                 dir, fs::directory_options::skip_permission_denied, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
            consider(*it);
    } else {
        for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
             it.increment(ec))
            consider(*it);
    }
    return removed;
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write,
                      const std::string& what) {
    const std::string tmp = temp_path_beside(path);
    std::error_code ec;
    try {
        write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, path, ec);  // atomic on POSIX: readers see the old file or the new one
    if (ec) {
        const std::string why = ec.message();
        fs::remove(tmp, ec);
        throw InputError(path, "", what + ": " + why);
    }
}

namespace {

// Writes all of `bytes` to a new file `path` with POSIX calls; false with errno set on failure
// (ENOSPC may only show at close, on some file systems).
bool write_new_file(const std::string& path, const char* bytes, size_t n) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) return false;
    while (n > 0) {
        const ssize_t w = ::write(fd, bytes, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            if (w == 0) errno = ENOSPC;
            const int e = errno;
            ::close(fd);
            errno = e;
            return false;
        }
        bytes += w;
        n -= static_cast<size_t>(w);
    }
    return ::close(fd) == 0;
}

}  // namespace

std::string folder_write_problem(const std::string& dir) {
    const std::string probe =
        temp_path_beside((fs::path(dir.empty() ? "." : dir) / "write-probe").string());
    const std::string block(64 * 1024, '\0');
    const bool ok = write_new_file(probe, block.data(), block.size());
    const std::string why = ok ? "" : std::strerror(errno);
    std::error_code ec;
    fs::remove(probe, ec);
    return why;
}

void write_file_atomically(const std::string& path, const std::string& bytes,
                           const std::string& what) {
    write_atomically(
        path,
        [&](const std::string& tmp) {
            if (!write_new_file(tmp, bytes.data(), bytes.size())) {
                const int e = errno;
                const std::string why = what + ": " + std::strerror(e);
                if (e == ENOSPC || e == EDQUOT || e == EROFS || e == EACCES || e == EPERM)
                    throw UnwritableFolderError(path, "", why);
                throw InputError(path, "", why);
            }
        },
        what);
}

}  // namespace clshade
