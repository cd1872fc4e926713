// libmobman_data.so: the data directory of an installed tree is found from
// this library's own file, so that a moved prefix still finds its data and
// a program linking the installed package finds the package's data (not
// the source tree's, which may be gone).
#include "mobman/model/data_directory.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace mobman {

std::string InstalledDataDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&InstalledDataDirectory), &info) == 0 ||
      info.dli_fname == nullptr) {
    return "";
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path lib = fs::canonical(fs::path(info.dli_fname), ec);
  if (ec) return "";
  const fs::path data = (lib.parent_path() / MOBMAN_DATA_FROM_LIBDIR).lexically_normal();
  if (!fs::is_directory(data / "robots", ec)) return "";
  std::string out = data.string();
  if (!out.empty() && out.back() == '/') out.pop_back();
  return out;
}

std::string DataDirectory() {
  if (const char* env = std::getenv("MOBMAN_DATA_DIR"); env != nullptr && *env != '\0') return env;
  if (std::string installed = InstalledDataDirectory(); !installed.empty()) return installed;
  return MOBMAN_DATA_DIR;
}

}  // namespace mobman
