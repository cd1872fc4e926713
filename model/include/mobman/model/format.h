// Numbers as mobman's messages print them.
#ifndef MOBMAN_MODEL_FORMAT_H_
#define MOBMAN_MODEL_FORMAT_H_

#include <string>

namespace mobman {

/// A number as the messages print it: `precision` significant digits,
/// the shortest form (ostream's default formatting).
std::string FormatNumber(double v, int precision = 6);

}  // namespace mobman

#endif  // MOBMAN_MODEL_FORMAT_H_
