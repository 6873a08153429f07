#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace agglo::app {

namespace {
std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}
}  // namespace

Progress::Progress(std::string label, double total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      quiet_(quiet),
      terminal_(::isatty(STDERR_FILENO) == 1),
      start_(Clock::now()),
      last_print_(start_) {}

std::string Progress::line(double done, const std::string& detail) const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double fraction = total_ > 0 ? std::clamp(done / total_, 0.0, 1.0) : 0.0;
  const double left = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : NAN;
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    return fmt::format("\r{} [{}{}] {:5.1f}% {} ETA {}   ", label_, std::string(filled, '#'),
                       std::string(kWidth - filled, '.'), 100 * fraction, detail, clock_text(left));
  }
  return fmt::format("{}: {:5.1f}% {} elapsed {} ETA {}\n", label_, 100 * fraction, detail,
                     clock_text(elapsed), clock_text(left));
}

void Progress::update(double done, const std::string& detail) {
  if (quiet_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (terminal_ ? 0.2 : 5.0)) return;
  last_print_ = now;
  std::fputs(line(done, detail).c_str(), stderr);
  std::fflush(stderr);
}

void Progress::finish(const std::string& detail) {
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  if (terminal_) std::fputs("\n", stderr);
  std::fputs(fmt::format("{}: done in {} {}\n", label_, clock_text(elapsed), detail).c_str(),
             stderr);
}

}  // namespace agglo::app
