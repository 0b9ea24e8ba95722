// clshade — line-level helpers shared by the OBJ and MTL loaders.
#include "loaders/text_lines.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/errors.h"

namespace clshade {
namespace text {

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
}  // namespace

std::string read_file(const std::string& path, const char* kind) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw InputError(path, "", std::string(kind) + " not found");
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path, "", std::string(kind) + " expected, found a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", std::string("cannot open ") + kind + " for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(path, "", std::string("error while reading ") + kind);
    return ss.str();
}

void reject_binary(const std::string& path, const std::string& content) {
    size_t line = 1;
    for (size_t i = 0; i < content.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(content[i]);
        if (c == '\n') { ++line; continue; }
        const bool control = (c < 0x20 && c != '\t' && c != '\r' && c != '\v' && c != '\f') ||
                             c == 0x7F;
        if (control) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "0x%02X", c);
            throw InputError(path, "line " + std::to_string(line),
                             std::string("binary (non-text) content: byte ") + hex +
                                 " at offset " + std::to_string(i));
        }
    }
}

std::vector<Line> split_lines(const std::string& content) {
    std::vector<Line> lines;
    size_t number = 1, i = 0;
    if (content.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // a UTF-8 byte-order mark (Windows editors)
    std::string pending;       // text of a line continued with a trailing backslash
    size_t pending_number = 0;
    while (i < content.size()) {
        size_t end = i;
        while (end < content.size() && content[end] != '\n' && content[end] != '\r') ++end;
        std::string text = content.substr(i, end - i);
        // Line ending: \r\n, \n or a lone \r.
        size_t next = end;
        if (next < content.size()) {
            if (content[next] == '\r' && next + 1 < content.size() && content[next + 1] == '\n')
                next += 2;
            else
                next += 1;
        }
        if (pending_number == 0) pending_number = number;
        if (!text.empty() && text.back() == '\\') {
            text.pop_back();
            pending += text + " ";
        } else {
            lines.push_back({pending_number, pending + text});
            pending.clear();
            pending_number = 0;
        }
        ++number;
        i = next;
    }
    if (pending_number != 0) lines.push_back({pending_number, pending});
    return lines;
}

std::vector<std::string> tokens(const std::string& s) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && is_space(s[i])) ++i;
        size_t j = i;
        while (j < s.size() && !is_space(s[j])) ++j;
        if (j > i) out.emplace_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

std::string rest_after_keyword(const std::string& s) {
    size_t i = 0;
    while (i < s.size() && is_space(s[i])) ++i;
    while (i < s.size() && !is_space(s[i])) ++i;
    while (i < s.size() && is_space(s[i])) ++i;
    size_t e = s.size();
    while (e > i && is_space(s[e - 1])) --e;
    return s.substr(i, e - i);
}

bool parse_double(const std::string& token, double& value) {
    if (token.empty()) return false;
    const char* begin = token.c_str();
    char* end = nullptr;
    errno = 0;
    value = std::strtod(begin, &end);
    // ERANGE on underflow (denormals) is harmless; overflow gives +-HUGE_VAL, caught as non-finite.
    return end == begin + token.size();
}

bool parse_int(const std::string& token, long long& value) {
    if (token.empty()) return false;
    const char* begin = token.c_str();
    char* end = nullptr;
    errno = 0;
    value = std::strtoll(begin, &end, 10);
    return end == begin + token.size() && errno != ERANGE;
}

}  // namespace text
}  // namespace clshade
