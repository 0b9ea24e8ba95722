#include "common/files.h"

#include <unistd.h>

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

void write_file_atomically(const std::string& path, const std::string& bytes,
                           const std::string& what) {
    write_atomically(
        path,
        [&](const std::string& tmp) {
            std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
            f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
            f.close();
            if (!f) throw InputError(path, "", what);
        },
        what);
}

}  // namespace clshade
