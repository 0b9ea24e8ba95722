// clshade — line-level helpers shared by the OBJ and MTL loaders (internal to loaders/).
//
// Both formats are line based; every error must name its line (SPEC §5), so the loaders read the
// whole file, refuse binary content up front, and walk it line by line with these helpers.
#pragma once

#include <string>
#include <vector>

namespace clshade {
namespace text {

// Reads a whole file. Throws InputError(path, "", what) naming `kind` ("OBJ file", "MTL file")
// when it is missing, a directory or unreadable.
std::string read_file(const std::string& path, const char* kind);

// Throws InputError(path, "line N", ...) at the first byte that cannot be in a text file (NUL and
// the C0 controls other than \t \n \v \f \r, and DEL). Bytes >= 0x80 are allowed (UTF-8 names).
void reject_binary(const std::string& path, const std::string& content);

// One logical line: its 1-based number and its text without the line ending (\n, \r\n or a lone
// \r) and with a trailing `\` continuation joined to the next line.
struct Line {
    size_t number;
    std::string text;
};
std::vector<Line> split_lines(const std::string& content);

// Whitespace-separated tokens of a line (spaces, tabs, \v, \f).
std::vector<std::string> tokens(const std::string& s);

// The line after its first token, with surrounding whitespace removed (names may hold spaces).
std::string rest_after_keyword(const std::string& s);

// Strict number parsing: the whole token must be a number. Returns false on malformed input;
// `value` may then be anything. Finite-ness is checked separately by the caller.
bool parse_double(const std::string& token, double& value);
// Integer parsing into long long; false on malformed or overflowing input.
bool parse_int(const std::string& token, long long& value);

}  // namespace text
}  // namespace clshade
