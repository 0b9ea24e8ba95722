// clshade — helpers for the loader tests: a per-test scratch folder and error capture.
#pragma once

#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"

namespace clshade::testing_loaders {

// A fresh folder per test, removed afterwards.
class ScratchDir {
public:
    ScratchDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : name)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        root_ = std::filesystem::temp_directory_path() /
                ("clshade_loaders_" + std::to_string(::getpid()) + "_" + name);
        std::filesystem::remove_all(root_);
        std::filesystem::create_directories(root_);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(root_, ec);
    }
    // Writes `content` byte for byte to root/relative and returns the full path.
    std::string write(const std::string& relative, const std::string& content) const {
        const std::filesystem::path p = root_ / relative;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream out(p, std::ios::binary);
        out << content;
        return p.string();
    }
    std::string path(const std::string& relative) const { return (root_ / relative).string(); }

private:
    std::filesystem::path root_;
};

// Runs f and returns the InputError's message; records a failure if f does not throw one.
inline std::string input_error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected an InputError, got another exception: " << e.what();
        return "";
    }
    ADD_FAILURE() << "expected an InputError, nothing was thrown";
    return "";
}

}  // namespace clshade::testing_loaders
