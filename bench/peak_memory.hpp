#pragma once
// Peak resident memory of one benchmark case: the kernel's high-water mark (VmHWM) is reset
// before the scene is built (writing 5 to /proc/self/clear_refs) and read after the timed loop, so
// each case reports its own peak, not the process's (memory freed by earlier cases is handed back
// to the system first). Linux and glibc only; 0 where it cannot be read.
#include <malloc.h>

#include <fstream>
#include <sstream>
#include <string>

namespace agglo::bench {

inline double status_kib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field + ":", 0) == 0) {
      std::istringstream words(line.substr(field.size() + 1));
      double kib = 0;
      words >> kib;
      return kib;
    }
  return 0;
}

class PeakMemory {
 public:
  PeakMemory() {
    // Memory the earlier cases freed goes back to the system first: reused, it would not count.
    ::malloc_trim(0);
    std::ofstream("/proc/self/clear_refs") << "5";
    start_kib_ = status_kib("VmRSS");
  }
  // Bytes by which the peak rose above the resident size at construction.
  double rise_bytes() const { return 1024.0 * (status_kib("VmHWM") - start_kib_); }

 private:
  double start_kib_ = 0;
};

}  // namespace agglo::bench
