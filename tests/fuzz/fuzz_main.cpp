// One libFuzzer executable per reader: AGGLO_FUZZ_TARGET names the entry point of
// fuzz_targets.hpp it drives.
#include <omp.h>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  omp_set_num_threads(1);  // one input at a time; threads would only blur the reports
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  agglo::fuzz::AGGLO_FUZZ_TARGET(data, size);
  return 0;
}
