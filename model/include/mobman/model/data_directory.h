// Where mobman's shipped data is: robots, rules, scenarios, configurations,
// identified models, sweeps and plot scripts (libmobman_data.so).
#ifndef MOBMAN_MODEL_DATA_DIRECTORY_H_
#define MOBMAN_MODEL_DATA_DIRECTORY_H_

#include <string>

namespace mobman {

/// The data directory, in this order: the environment variable
/// MOBMAN_DATA_DIR if it is set and not empty; the installed tree's
/// share/mobman/ next to the lib/ that holds libmobman_data.so, wherever
/// the installed prefix has been moved to (InstalledDataDirectory()); else
/// studies/ of the source tree the library was built from.
std::string DataDirectory();

/// share/mobman/ of the installed tree libmobman_data.so belongs to, or ""
/// when the library is not in an installed tree (a build tree), that is when
/// `<lib>/../share/mobman/robots/` does not exist.
std::string InstalledDataDirectory();

}  // namespace mobman

#endif  // MOBMAN_MODEL_DATA_DIRECTORY_H_
