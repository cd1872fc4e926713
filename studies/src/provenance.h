// What program wrote a result: mobman's version (the CMake project's) and
// the git commit it was built from, "unknown" outside a git checkout,
// "<hash>-dirty" when tracked files differed from that commit at build time
// (cmake/provenance.cmake writes the definitions at every build).
#ifndef MOBMAN_STUDIES_PROVENANCE_H_
#define MOBMAN_STUDIES_PROVENANCE_H_

namespace mobman {

const char* MobmanVersion();
const char* MobmanCommit();

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PROVENANCE_H_
