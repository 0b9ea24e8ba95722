#include "tests/support/process.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace clshade::testing {

namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

bool file_exists(const std::string& path) { return fs::exists(path); }

ProcessResult run_command(const std::string& command) {
    TempDir tmp;
    std::string full =
        "(" + command + ") <" + "/dev/null >" + tmp.file("out") + " 2>" + tmp.file("err");
    int raw = std::system(full.c_str());
    ProcessResult r;
    if (raw == -1) throw std::runtime_error("cannot run: " + command);
    if (WIFEXITED(raw))
        r.status = WEXITSTATUS(raw);
    else if (WIFSIGNALED(raw))
        r.status = 128 + WTERMSIG(raw);
    r.out = read_file(tmp.file("out"));
    r.err = read_file(tmp.file("err"));
    return r;
}

TempDir::TempDir() {
    std::string pattern = (fs::temp_directory_path() / "clshade-test-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& text) const {
    std::string p = file(name);
    fs::create_directories(fs::path(p).parent_path());
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p;
}

}  // namespace clshade::testing
