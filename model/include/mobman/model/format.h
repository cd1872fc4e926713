// Numbers as mobman's messages print them.
#ifndef MOBMAN_MODEL_FORMAT_H_
#define MOBMAN_MODEL_FORMAT_H_

#include <cstddef>
#include <string>

namespace mobman {

/// A number as the messages print it: `precision` significant digits,
/// the shortest form (ostream's default formatting).
std::string FormatNumber(double v, int precision = 6);

/// The offset of the first byte of `text` that is not part of a well-formed
/// UTF-8 sequence (RFC 3629: no overlong forms, no surrogates, at most
/// U+10FFFF), or std::string::npos if there is none. JSON is UTF-8: a name
/// that is not cannot be recorded in a result.
std::size_t InvalidUtf8At(const std::string& text);

}  // namespace mobman

#endif  // MOBMAN_MODEL_FORMAT_H_
