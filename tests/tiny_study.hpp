#pragma once
// The tiny real study the study tests run, locally and through Slurm: 2 size ratios x 2
// frictions x 1 sample, ~150-particle granules, a short strain at a large inertial number
// (layered over data/presets/quick.toml).
namespace agglo::test {

inline const char* kTinyStudy = R"(
[granule]
particles = 150
[pack]
particles = 1500
[compress]
strain_max = 0.08
inertial_number = 1e-2
relax_time = 5e-6
output_every = 200
[run]
checkpoint_every = 20000
[study]
friction = [0.0, 0.6]
size_ratio = [1.0, 2.0]
samples = 1
jobs = 2
threads_per_job = 1
)";

}  // namespace agglo::test
