#include "mobman/model/input_limits.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

std::string FormatBytes(std::size_t bytes) {
  const char* units[] = {"GiB", "MiB", "KiB"};
  const std::size_t scale[] = {std::size_t(1) << 30, std::size_t(1) << 20, std::size_t(1) << 10};
  for (int k = 0; k < 3; ++k) {
    if (bytes >= scale[k] && bytes % scale[k] == 0) {
      return std::to_string(bytes / scale[k]) + " " + units[k];
    }
  }
  return std::to_string(bytes) + " bytes";
}

namespace {

// Every mapping of the document, recursively: a key given twice is an
// error (YAML 1.2 requires keys to be unique; yaml-cpp keeps the first).
// `budget` bounds the values visited: aliases can make a small file expand
// exponentially ("billion laughs"), and no configuration has millions.
void CheckUniqueKeys(const YAML::Node& n, const std::string& where, int depth, long* budget) {
  if (depth > 64) throw InputError(where + ": nested deeper than 64 levels");
  if (--*budget < 0) {
    throw InputError(where + ": more than 2000000 values (counting what its aliases repeat)");
  }
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      // Every key of every file is a name: a list, a mapping or nothing
      // as a key ("? [a]", "? {a: 1}", "? ") would reach the readers as a
      // conversion error of yaml-cpp instead of this message.
      if (!kv.first.IsScalar()) {
        throw InputError(where + ", line " + std::to_string(kv.first.Mark().line + 1) +
                         ": a key must be a name, not " +
                         (kv.first.IsSequence() ? "a list"
                          : kv.first.IsMap()    ? "a mapping"
                                                : "empty or null"));
      }
      if (!seen.insert(kv.first.Scalar()).second) {
        throw InputError(where + ", line " + std::to_string(kv.first.Mark().line + 1) + ": key '" +
                         kv.first.Scalar() + "' is given twice in one mapping");
      }
      CheckUniqueKeys(kv.second, where, depth + 1, budget);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) CheckUniqueKeys(e, where, depth + 1, budget);
  }
}

}  // namespace

YAML::Node LoadYaml(const std::string& text, const std::string& where) {
  if (const std::size_t bad = InvalidUtf8At(text); bad != std::string::npos) {
    const long line = 1 + std::count(text.begin(), text.begin() + long(bad), '\n');
    throw InputError(where + ", line " + std::to_string(line) +
                     ": not valid UTF-8 (YAML files are UTF-8 text)");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ", line " + std::to_string(e.mark.line + 1) +
                     ": not valid YAML: " + e.msg);
  }
  long budget = 2000000;
  CheckUniqueKeys(root, where, 0, &budget);
  return root;
}

InputFile::InputFile(const std::string& path, const std::string& what) {
  if (InvalidUtf8At(path) != std::string::npos) {
    throw InputError(what + " '" + path +
                     "': the path is not valid UTF-8 (the results record their inputs' paths in "
                     "JSON, which is UTF-8); rename the file");
  }
  // Non-blocking: a FIFO without a writer would block open() for ever.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(what + " '" + path + "': cannot be opened (" + std::strerror(errno) +
                     "; does it exist and is it readable?)");
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(what + " '" + path + "': " +
                     (S_ISDIR(st.st_mode) ? "is a directory, expected a file"
                                          : "is not a regular file (a FIFO, a device or a "
                                            "socket is not read), expected a file"));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  buf_ = std::make_unique<__gnu_cxx::stdio_filebuf<char>>(fd, std::ios::in | std::ios::binary);
  in_.rdbuf(buf_.get());
}

InputFile::~InputFile() = default;

std::string ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  InputFile file(path, what);
  std::istream& in = file.stream();
  std::string text;
  char buffer[1 << 16];
  while (in) {
    try {
      in.read(buffer, sizeof buffer);
    } catch (const std::ios_base::failure&) {  // a read error (EIO: /proc/self/mem)
      throw InputError(what + " '" + path + "': cannot be read (" + std::strerror(errno) + ")");
    }
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw InputError(what + " '" + path + "': larger than the limit of " +
                       FormatBytes(max_bytes) + " (docs/reliability.md#input-limits)");
    }
  }
  if (in.bad()) throw InputError(what + " '" + path + "': cannot be read");
  return text;
}

}  // namespace mobman
