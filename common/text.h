// clshade — names are bytes. Material names, file names and messages come from files that other
// programs wrote (3ds Max writes Latin-1), but JSON output, the HTML report and terminals want
// UTF-8: these helpers decide what a byte string is and how to show it.
#pragma once

#include <string>

namespace clshade {

// True when `s` is well-formed UTF-8 (RFC 3629: no overlongs, no surrogates, ≤ U+10FFFF).
bool is_valid_utf8(const std::string& s);

// Each byte as the code point of the same value (ISO 8859-1), UTF-8 encoded: total, reversible,
// and right for the Latin-1 that most non-UTF-8 exporters write.
std::string latin1_to_utf8(const std::string& s);

// `s` itself when it is valid UTF-8, else latin1_to_utf8(s).
std::string readable_utf8(const std::string& s);

}  // namespace clshade
