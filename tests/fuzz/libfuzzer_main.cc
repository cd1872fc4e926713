// The libFuzzer entry points: one binary for all readers, the target chosen
// by MOBMAN_FUZZ_TARGET (scripts/fuzz.sh sets it; docs/reliability.md).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_targets.h"

namespace {
const mobman::fuzz::Target* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (std::getenv("MOBMAN_FUZZ_LIST")) {  // for scripts/fuzz.sh: "name seed;seed..." lines
    for (const auto& t : mobman::fuzz::Targets()) std::printf("%s %s\n", t.name, t.seeds);
    std::exit(0);
  }
  const char* name = std::getenv("MOBMAN_FUZZ_TARGET");
  target = name ? mobman::fuzz::FindTarget(name) : nullptr;
  if (!target) {
    std::string names;
    for (const auto& t : mobman::fuzz::Targets()) names += std::string(" ") + t.name;
    std::fprintf(stderr, "mobman_fuzz: set MOBMAN_FUZZ_TARGET to one of:%s\n", names.c_str());
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mobman::fuzz::RunInput(*target, data, size);
  return 0;
}
