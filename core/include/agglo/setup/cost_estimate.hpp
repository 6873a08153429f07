#pragma once
#include <cstddef>
#include <string>
// Time to science, stated before a run: what the stages of one parameter point cost (steps and
// particle-steps), and what that comes to in wall time on this machine, calibrated by a short
// timed run of the engine itself.
//
// Steps of a compression follow from the configuration alone: the time step is the one
// choose_time_step() will take for the point's size classes, the relaxation is bounded by
// compress.relax_time (size-ratio-1 granules meet the at-rest criterion sooner: the bound is an
// upper estimate), and the loading lasts strain travel / (platen speed x dt), the platen speed
// set by compress.inertial_number through the number-mean radius of the size distribution (or
// compress.platen_speed over the granule's expected diameter).
//
// Steps of a packing are not known beforehand (it ends when at rest): they are estimated from
// agglo-pack's own runs at the defaults, measured at 2000 particles per size ratio
// (docs/packing.md), growing as N^0.1 (measured at size ratio 5 from 2000 to 7000 particles).
//
// Speed: particle-steps per second of a wet compression step and of a dry packing step, timed on
// a granule of the configured size built as a jittered fcc ball (dense, no two gaps equal). It
// runs about 10 % slower than agglo-pack's granules, so the estimate errs long; bench/RESULTS.md
// checks it against measured points.
#include <cstdint>

#include "agglo/engine/stability.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

// Number-mean diameter of the size distribution of docs/model.md#packing (m):
// 2 d_min d_max/(d_min + d_max).
double number_mean_diameter(double d_max, double size_ratio);
// Mean particle volume of the same distribution (m^3): (pi/6) <d^3>.
double mean_particle_volume(double d_max, double size_ratio);
// The expected diameter of the configuration's granule before it exists (m): granule.particles
// of the mean volume at a packing fraction of about 0.62.
double expected_granule_diameter(const Config& config);

struct CompressionSteps {
  StabilityLimits limits;    // the step's limits and the step
  double dt = 0;             // (s)
  double relax_steps = 0;    // at most compress.relax_time / dt
  double loading_steps = 0;  // to compress.strain_max
  double total() const { return relax_steps + loading_steps; }
};

// The steps of agglo-compress on a granule of granule.particles spheres drawn from the
// configured size distribution. Throws InputError where the compression itself would (an
// unstable requested step).
CompressionSteps compression_steps(const Config& config);

// The steps agglo-pack is expected to take for pack.particles at the configured size ratio.
double packing_steps(const Config& config);

struct Throughput {
  double wet_compression = 0;  // particle-steps/s of agglo-compress's step
  double dry_packing = 0;      // particle-steps/s of agglo-pack's step
  int threads = 1;
};

// Times `steps` steps of each kind on an fcc ball of `particles` spheres of d_max (capped at
// 4000: the rate per particle hardly changes above a few thousand), at `threads` threads.
Throughput measure_throughput(const Config& config, int particles, int threads, int steps = 300);

// The memory a run of `particles` spheres needs, known before anything is allocated (bytes):
// 10 MB of program and 2 KB a particle for a dry run (measured: agglo-pack holds 1.0 KB a
// particle when it starts loose, and the pair list of a dense packing about doubles that), 3 KB
// for a wet one (the liquid's longer reach lists about twice the pairs).
double memory_estimate(std::size_t particles, bool wet);

// What this machine can give a run without swapping: /proc/meminfo's MemAvailable (bytes), and
// MemTotal; 0 when it cannot be read.
struct MachineMemory {
  double available = 0, total = 0;
};
MachineMemory machine_memory();

// Throws InputError when `needed` bytes exceed what the machine has available, naming `what`
// (e.g. "pack.particles = 1000000000"), the estimate and the machine's memory.
void check_memory(double needed, const std::string& what);

// "2.1 GB", "350 MB".
std::string memory_text(double bytes);

}  // namespace agglo
