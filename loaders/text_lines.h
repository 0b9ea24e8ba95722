// clshade — line-level helpers shared by the OBJ and MTL loaders (internal to loaders/).
//
// Both formats are line based; every error must name its line (SPEC §5), so the loaders refuse
// binary content anywhere in a file before any other error and walk it line by line with these
// helpers. The MTL reader reads the whole file and splits it; the OBJ reader walks chunks of it
// in place on several threads (the second half of this file), with the same lines and numbers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// ---- Pieces for readers that walk a file in chunks, in place (the OBJ reader) ----------------
// They give the same answers as the functions above without a std::string per line or token.

// The separators tokens() splits on.
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

// The first '\n' or '\r' in [p, end), or end.
inline const char* find_line_end(const char* p, const char* end) {
#if defined(__SSE2__)
    const __m128i nl = _mm_set1_epi8('\n'), cr = _mm_set1_epi8('\r');
    while (end - p >= 16) {
        const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        const int m = _mm_movemask_epi8(_mm_or_si128(_mm_cmpeq_epi8(x, nl), _mm_cmpeq_epi8(x, cr)));
        if (m != 0) return p + __builtin_ctz(static_cast<unsigned>(m));
        p += 16;
    }
#endif
    while (p < end && *p != '\n' && *p != '\r') ++p;
    return p;
}

// The line ending at `p` (a '\n' or '\r' found by find_line_end): where the next line starts.
inline const char* skip_line_end(const char* p, const char* end) {
    if (p == end) return p;
    return (*p == '\r' && p + 1 < end && p[1] == '\n') ? p + 2 : p + 1;
}

// Whether byte b of a buffer starts one of split_lines' lines: it follows a line ending that does
// not end a `\` continuation. [lo, hi) are the bytes known, lo starts a line, lo < b <= hi; a
// '\r' just before hi may be the first half of a "\r\n", so it never counts there.
inline bool starts_line(const char* lo, const char* b, const char* hi) {
    const char c = b[-1];
    const char* ending;
    if (c == '\n') {
        ending = (b - lo >= 2 && b[-2] == '\r') ? b - 2 : b - 1;
    } else if (c == '\r') {
        if (b == hi || *b == '\n') return false;
        ending = b - 1;
    } else {
        return false;
    }
    return !(ending > lo && ending[-1] == '\\');
}

// The first line start at or after `from` in [lo, hi), else hi (lo starts a line).
const char* next_line_start(const char* lo, const char* from, const char* hi);
// The last line start in (lo, hi] that is certain with nothing after hi known, else lo.
const char* last_line_start(const char* lo, const char* hi);

// split_lines' logical lines of [begin, end), one at a time and in place: begin starts a line
// (a caller at the start of a file skips its byte-order mark first). A line continued with a
// trailing `\` is joined into a scratch string exactly as split_lines joins it; the others point
// into the buffer. `number` is the 0-based physical line (within [begin, end)) the line starts on.
class LineWalker {
public:
    LineWalker(const char* begin, const char* end) : p_(begin), end_(end) {}
    bool next(const char*& b, const char*& e, size_t& number) {
        if (p_ >= end_) return false;
        number = line_;
        const char* q = find_line_end(p_, end_);
        if (q > p_ && q[-1] == '\\') return joined(q, b, e);
        b = p_;
        e = q;
        ++line_;
        p_ = skip_line_end(q, end_);
        return true;
    }
    size_t lines() const { return line_; }  // physical lines walked so far

private:
    bool joined(const char* q, const char*& b, const char*& e);
    const char* p_;
    const char* end_;
    size_t line_ = 0;
    std::string scratch_;
};

// The line after its first token, trimmed (rest_after_keyword on [b, e)).
void rest_after_keyword(const char*& b, const char*& e);

// reject_binary over a piece of a file: the offset of its first byte that cannot be in a text
// file, or n; `newlines` gets the number of '\n' before that offset.
size_t find_binary(const char* p, size_t n, size_t& newlines);
// What reject_binary throws for byte `c` at file offset `offset` on '\n'-counted line `line`.
[[noreturn]] void throw_binary(const std::string& path, size_t line, unsigned char c,
                               std::uint64_t offset);

// parse_double / parse_int on [b, e), with the same answers as the std::string versions
// (strtod/strtoll on the whole token). parse_double reads plain decimal numbers with fast_float
// (correctly rounded, as glibc's strtod) and hands everything else (a leading '+', hex, inf,
// nan, overflow) to strtod.
bool parse_double(const char* b, const char* e, double& value);
bool parse_int(const char* b, const char* e, long long& value);
// parse_double on the token that starts at p and ends at the next blank (or e), found while
// reading it; p is left at its end. Inline, the common [-]digits[.digits] with at most 19 digits
// and a mantissa up to 2^53: mantissa / 10^k (k <= 22) is then one correctly rounded division of
// two exact doubles, which is what strtod and fast_float return (Clinger's fast path); the rest
// goes to fast_float, then strtod.
bool parse_double_token_general(const char*& p, const char* e, double& value);
inline bool parse_double_token(const char*& p, const char* e, double& value) {
    static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const char* q = p;
    const bool negative = q < e && *q == '-';
    if (negative) ++q;
    unsigned long long m = 0;
    const char* first = q;
    for (; q < e && static_cast<unsigned>(static_cast<unsigned char>(*q)) - '0' <= 9u; ++q)
        m = m * 10 + static_cast<unsigned>(*q - '0');
    size_t digits = static_cast<size_t>(q - first), fraction = 0;
    if (q < e && *q == '.') {
        const char* f = ++q;
        for (; q < e && static_cast<unsigned>(static_cast<unsigned char>(*q)) - '0' <= 9u; ++q)
            m = m * 10 + static_cast<unsigned>(*q - '0');
        fraction = static_cast<size_t>(q - f);
        digits += fraction;
    }
    if (digits == 0 || digits > 19 || m > (1ull << 53) || (q < e && !is_blank(*q)))
        return parse_double_token_general(p, e, value);
    double v = static_cast<double>(m);
    if (fraction > 0) v /= kPow10[fraction];
    value = negative ? -v : v;
    p = q;
    return true;
}

// The digits [b, e) as the magnitude of a long long (of a negative one when `negative`), or false.
bool long_integer(const char* b, const char* e, bool negative, unsigned long long& value);

// The integer strtoll reads at p (an optional sign, then decimal digits), stopping at the first
// other byte: p is left there. False when there is no digit or the value overflows long long.
// (So parse_int(b, e) is parse_int_prefix from b that stops at e.)
inline bool parse_int_prefix(const char*& p, const char* e, long long& value) {
    const char* q = p;
    const bool negative = q < e && *q == '-';
    if (q < e && (*q == '-' || *q == '+')) ++q;
    const char* digits = q;
    unsigned long long v = 0;
    for (; q < e; ++q) {
        const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(*q)) - '0';
        if (d > 9) break;
        v = v * 10 + d;  // wraps past 19 digits: checked below
    }
    const size_t n = static_cast<size_t>(q - digits);
    if (n == 0) return false;
    // 10^18 < 2^63: only longer ones can overflow
    if (n > 18 && !long_integer(digits, q, negative, v)) return false;
    value = negative ? static_cast<long long>(0ull - v) : static_cast<long long>(v);
    p = q;
    return true;
}

// A file read piece by piece, with read_file's errors. Regular files are read with pread as
// asked; anything else (a pipe, a device) is read whole when opened.
class FileReader {
public:
    FileReader(const std::string& path, const char* kind);
    ~FileReader();
    FileReader(const FileReader&) = delete;
    FileReader& operator=(const FileReader&) = delete;
    std::uint64_t size() const { return size_; }
    // Reads up to n bytes at `offset` into dst; fewer only at the end of the file. Throws
    // InputError(path, "", "error while reading <kind>").
    size_t read(std::uint64_t offset, char* dst, size_t n) const;

private:
    std::string path_, kind_;
    int fd_ = -1;
    std::string content_;  // the whole file when it is not a regular file
    std::uint64_t size_ = 0;
};

}  // namespace text
}  // namespace clshade
