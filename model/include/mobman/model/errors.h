// The error taxonomy of mobman (docs/reliability.md): what every library
// throws, and how the command line reports it.
//   InputError      a caller's or a file's mistake      exit status 2
//   NumericalError  a computation that could not go on  exit status 1
//   OutputError     a result file not written           exit status 4
// Anything else that escapes is a bug (exit status 3). An expected
// numerical outcome (a step failure, no path, no convergence) is a status in
// a result, not an exception (STYLE.md, "Errors: three kinds"); a
// NumericalError is for the places whose caller has no status to read.
//
// Header only, with no dependency, so that every library (the CVODE wrapper
// built with hidden visibility among them) throws the same types: the
// classes are exported so that a catch in another shared object matches.
#ifndef MOBMAN_MODEL_ERRORS_H_
#define MOBMAN_MODEL_ERRORS_H_

#include <stdexcept>
#include <string>

/// Exported from every shared object that throws them (the CVODE wrapper
/// is built with hidden visibility).
#define MOBMAN_ERROR_API __attribute__((visibility("default")))

namespace mobman {

/// The message with each NUL byte written as the four characters backslash,
/// x, 0, 0: what() is a C string, so a NUL echoed from a file (a log's
/// field) cut the message there.
inline std::string WithoutNul(std::string message) {
  for (std::size_t at = message.find('\0'); at != std::string::npos;
       at = message.find('\0', at + 4)) {
    message.replace(at, 1, "\\x00");
  }
  return message;
}

/// A caller's or a file's mistake: the message names the file, the element
/// or field, the offending value and what was expected. Thrown in every
/// build type; the command line turns it into one line and exit status 2.
class MOBMAN_ERROR_API InputError : public std::runtime_error {
 public:
  /// The message, its NUL bytes written out (WithoutNul).
  explicit InputError(const std::string& message) : std::runtime_error(WithoutNul(message)) {}
  /// A message without NUL bytes (a C string has none).
  explicit InputError(const char* message) : std::runtime_error(message) {}
};

/// A result file could not be written (disk full, quota, file size limit,
/// permissions): not the input's fault. The command line reports it with
/// exit status 4 (docs/reliability.md).
class MOBMAN_ERROR_API OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A computation that could not go on (an integrator that cannot meet its
/// tolerance, a factorization of a singular matrix) on input that passed
/// every check: a result, reported with exit status 1, not a bug.
class MOBMAN_ERROR_API NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mobman

#endif  // MOBMAN_MODEL_ERRORS_H_
