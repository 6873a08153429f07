#pragma once
// agglo-study --estimate: the grid's cost before it runs
// (core/include/agglo/setup/cost_estimate.hpp): each stage's runs, steps and particle-steps, and
// the wall time on this machine at the speed a short timed run of the engine measured.
#include <string>

#include "agglo/setup/config.hpp"
#include "grid.hpp"

namespace agglo::study {

// The table and the totals as text. `threads` is each point's thread count; the grid runs
// study.jobs points at once.
std::string estimate_text(const Grid& grid, const Config& config, int threads);

}  // namespace agglo::study
