// clshade — line-level helpers shared by the OBJ and MTL loaders.
#include "loaders/text_lines.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <fast_float/fast_float.h>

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
    size_t newlines = 0;
    const size_t at = find_binary(content.data(), content.size(), newlines);
    if (at < content.size())
        throw_binary(path, 1 + newlines, static_cast<unsigned char>(content[at]), at);
}

std::vector<Line> split_lines(const std::string& content) {
    std::vector<Line> lines;
    size_t number = 1, i = 0;
    if (content.compare(0, 3, "\xEF\xBB\xBF") == 0)
        i = 3;            // a UTF-8 byte-order mark (Windows editors)
    std::string pending;  // text of a line continued with a trailing backslash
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

// ---- chunked, in-place reading ----------------------------------------------------------------

const char* next_line_start(const char* lo, const char* from, const char* hi) {
    const char* b = from > lo ? from : lo + 1;
    while (b < hi) {
        if (b[-1] == '\n' || b[-1] == '\r') {
            if (starts_line(lo, b, hi)) return b;
            ++b;
            continue;
        }
        const char* q = find_line_end(b, hi);  // the next candidate follows the next ending
        if (q == hi) return hi;
        b = q + 1;
    }
    return hi;
}

const char* last_line_start(const char* lo, const char* hi) {
    for (const char* b = hi; b > lo; --b)
        if ((b[-1] == '\n' || b[-1] == '\r') && starts_line(lo, b, hi)) return b;
    return lo;
}

bool LineWalker::joined(const char* q, const char*& b, const char*& e) {
    scratch_.clear();
    for (;;) {
        // A physical line ending in `\`: without it, and a space, then the next one.
        scratch_.append(p_, static_cast<size_t>(q - 1 - p_));
        scratch_ += ' ';
        ++line_;
        p_ = skip_line_end(q, end_);
        if (p_ >= end_) break;
        q = find_line_end(p_, end_);
        if (!(q > p_ && q[-1] == '\\')) {
            scratch_.append(p_, static_cast<size_t>(q - p_));
            ++line_;
            p_ = skip_line_end(q, end_);
            break;
        }
    }
    b = scratch_.data();
    e = b + scratch_.size();
    return true;
}

void rest_after_keyword(const char*& b, const char*& e) {
    while (b < e && is_space(*b)) ++b;
    while (b < e && !is_space(*b)) ++b;
    while (b < e && is_space(*b)) ++b;
    while (e > b && is_space(e[-1])) --e;
}

namespace {
// NUL and the C0 controls other than \t \n \v \f \r (9 to 13), and DEL.
inline bool is_binary(unsigned char c) { return c < 9 || (c >= 14 && c < 32) || c == 0x7F; }
}  // namespace

size_t find_binary(const char* p, size_t n, size_t& newlines) {
    const unsigned char* u = reinterpret_cast<const unsigned char*>(p);
    size_t nl = 0, i = 0;
#if defined(__SSE2__)
    const __m128i zero = _mm_setzero_si128(), lf = _mm_set1_epi8('\n'), del = _mm_set1_epi8(0x7F);
    const __m128i eight = _mm_set1_epi8(8), fourteen = _mm_set1_epi8(14),
                  seventeen = _mm_set1_epi8(17);
    while (i + 16 <= n) {
        // Up to 255 blocks of 16 bytes: each lane of `count` counts its '\n's.
        __m128i count = zero;
        int bad = 0;
        const size_t stop = std::min(n - 15, i + 255 * 16);
        size_t j = i;
        for (; j < stop; j += 16) {
            const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(u + j));
            // c <= 8, 14 <= c <= 31 (c - 14 <= 17 unsigned), c == 0x7F
            const __m128i low = _mm_cmpeq_epi8(_mm_subs_epu8(x, eight), zero);
            const __m128i mid =
                _mm_cmpeq_epi8(_mm_subs_epu8(_mm_sub_epi8(x, fourteen), seventeen), zero);
            bad = _mm_movemask_epi8(_mm_or_si128(_mm_or_si128(low, mid), _mm_cmpeq_epi8(x, del)));
            if (bad != 0) break;
            count = _mm_sub_epi8(count, _mm_cmpeq_epi8(x, lf));
        }
        const __m128i sums = _mm_sad_epu8(count, zero);
        nl += static_cast<size_t>(_mm_cvtsi128_si32(sums)) +
              static_cast<size_t>(_mm_cvtsi128_si32(_mm_unpackhi_epi64(sums, sums)));
        i = j;
        if (bad != 0) break;  // the scalar loop below finds the byte
    }
#endif
    for (; i < n; ++i) {
        if (is_binary(u[i])) break;
        nl += u[i] == '\n';
    }
    newlines = nl;
    return i;
}

void throw_binary(const std::string& path, size_t line, unsigned char c, std::uint64_t offset) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", c);
    throw InputError(path, "line " + std::to_string(line),
                     std::string("binary (non-text) content: byte ") + hex + " at offset " +
                         std::to_string(offset));
}

bool parse_double(const char* b, const char* e, double& value) {
    if (b == e) return false;
    const fast_float::from_chars_result r = fast_float::from_chars(b, e, value);
    if (r.ec == std::errc() && r.ptr == e && std::isfinite(value)) return true;
    // strtod for the rest: its answer is the rule (a leading '+', hex, inf and nan, overflow).
    const size_t n = static_cast<size_t>(e - b);
    char small[64];
    std::string large;
    const char* s = small;
    if (n < sizeof small) {
        std::memcpy(small, b, n);
        small[n] = '\0';
    } else {
        large.assign(b, e);
        s = large.c_str();
    }
    char* end = nullptr;
    errno = 0;
    value = std::strtod(s, &end);
    return end == s + n;
}

bool long_integer(const char* b, const char* e, bool negative, unsigned long long& value) {
    unsigned long long v = 0;
    for (; b < e; ++b)
        if (__builtin_mul_overflow(v, 10ull, &v) ||
            __builtin_add_overflow(v, static_cast<unsigned long long>(*b - '0'), &v))
            return false;
    if (v > (negative ? 9223372036854775808ull : 9223372036854775807ull)) return false;
    value = v;
    return true;
}

bool parse_double_token_general(const char*& p, const char* e, double& value) {
    const fast_float::from_chars_result r = fast_float::from_chars(p, e, value);
    if (r.ec == std::errc() && r.ptr != p && (r.ptr == e || is_space(*r.ptr)) &&
        std::isfinite(value)) {
        p = r.ptr;
        return true;
    }
    const char* t = p;
    while (p < e && !is_space(*p)) ++p;
    return parse_double(t, p, value);
}

bool parse_int(const char* b, const char* e, long long& value) {
    // strtoll's grammar for a token without spaces: an optional sign, then decimal digits only.
    return parse_int_prefix(b, e, value) && b == e;
}

FileReader::FileReader(const std::string& path, const char* kind) : path_(path), kind_(kind) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw InputError(path, "", std::string(kind) + " not found");
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path, "", std::string(kind) + " expected, found a directory");
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(path, "", std::string("cannot open ") + kind + " for reading");
    struct stat st;
    if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode)) {
        size_ = static_cast<std::uint64_t>(st.st_size);
        return;
    }
    // A pipe or a device: no offsets to read at, so all of it now, from this descriptor (a
    // second open of a pipe would wait for another writer).
    char block[1 << 16];
    for (;;) {
        const ssize_t r = ::read(fd_, block, sizeof block);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) {
            ::close(fd_);
            throw InputError(path, "", std::string("error while reading ") + kind);
        }
        if (r == 0) break;
        content_.append(block, static_cast<size_t>(r));
    }
    ::close(fd_);
    fd_ = -1;
    size_ = content_.size();
}

FileReader::~FileReader() {
    if (fd_ >= 0) ::close(fd_);
}

size_t FileReader::read(std::uint64_t offset, char* dst, size_t n) const {
    if (offset >= size_) return 0;
    n = static_cast<size_t>(std::min<std::uint64_t>(n, size_ - offset));
    if (fd_ < 0) {
        std::memcpy(dst, content_.data() + offset, n);
        return n;
    }
    size_t got = 0;
    while (got < n) {
        const ssize_t r = ::pread(fd_, dst + got, n - got, static_cast<off_t>(offset + got));
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) throw InputError(path_, "", "error while reading " + kind_);
        if (r == 0) break;  // the file shrank since it was opened
        got += static_cast<size_t>(r);
    }
    return got;
}

}  // namespace text
}  // namespace clshade
