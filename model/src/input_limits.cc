#include "mobman/model/input_limits.h"

#include <fstream>

#include "mobman/model/robot_description.h"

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

std::string ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(what + " '" + path +
                     "': cannot be opened (does it exist and is it readable?)");
  }
  std::string text;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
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
