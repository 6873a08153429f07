#pragma once
// The size of the scenes a test builds: full, or small under sanitizers (the asan preset sets
// AGGLO_TEST_SCALE=small), where a run is several times slower. A small scene keeps every
// assertion; only the sizes shrink.
#include <cstdlib>
#include <string>

namespace agglo::test {

inline bool small_scale() {
  const char* scale = std::getenv("AGGLO_TEST_SCALE");
  return scale != nullptr && std::string(scale) == "small";
}

}  // namespace agglo::test
