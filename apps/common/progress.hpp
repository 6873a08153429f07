#pragma once
// Progress of a long run: on a terminal, a bar redrawn in place with the rate and the time left;
// otherwise (a log file, CI) a plain line every few seconds; nothing with --quiet.
#include <chrono>
#include <cstdio>
#include <string>

namespace agglo::app {

class Progress {
 public:
  // `label` starts every line; `total` is the amount of work in the caller's unit (steps, strain).
  Progress(std::string label, double total, bool quiet);
  // `done` out of total; `detail` is shown after the bar (e.g. "KE 1.2e-12 J").
  void update(double done, const std::string& detail);
  // The last line, with the elapsed time.
  void finish(const std::string& detail);

 private:
  using Clock = std::chrono::steady_clock;
  std::string line(double done, const std::string& detail) const;

  std::string label_;
  double total_;
  bool quiet_, terminal_;
  Clock::time_point start_, last_print_;
};

}  // namespace agglo::app
