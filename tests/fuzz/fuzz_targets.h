// The readers of user input as fuzz targets (docs/reliability.md): one
// function per file kind, fed with arbitrary bytes. A reader may reject its
// input only with mobman::InputError (the one clear message the CLI prints
// with exit status 2); any other exception, a crash, a sanitizer report, a
// hang or an out-of-memory is a finding.
#ifndef MOBMAN_TESTS_FUZZ_FUZZ_TARGETS_H_
#define MOBMAN_TESTS_FUZZ_FUZZ_TARGETS_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mobman::fuzz {

struct Target {
  const char* name;       ///< corpus and regression folder name
  const char* file_name;  ///< name of the input file the reader is given
  const char* seeds;      ///< seed files, relative to the source tree, ';'-separated
  void (*read)(const std::string& path);
};

/// All targets, in a fixed order.
const std::vector<Target>& Targets();
/// The target named `name`, or nullptr.
const Target* FindTarget(const std::string& name);

/// Writes the bytes to the target's input file (in a scratch folder whose
/// siblings link to the shipped robots, rules and scenarios, so that the
/// relative paths of the project's own files resolve) and runs the reader.
/// Returns true if the reader accepted the input, false if it rejected it
/// with InputError; aborts the process (a finding) on anything else.
bool RunInput(const Target& target, const uint8_t* data, size_t size);

}  // namespace mobman::fuzz

#endif  // MOBMAN_TESTS_FUZZ_FUZZ_TARGETS_H_
