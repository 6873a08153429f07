#pragma once
// Whole-scene measures that observers and tests read: energies, momenta, contact counts. Every sum
// is an ordered_sum, so the numbers are the same for any thread count.
#include <cstddef>

#include "agglo/forces.hpp"
#include "agglo/particles.hpp"
#include "agglo/vec3.hpp"

namespace agglo {

// Translational + rotational kinetic energy (J).
double kinetic_energy(const ParticleStore& particles);
// Sum of m v (kg m/s).
Vec3 linear_momentum(const ParticleStore& particles);
// Sum of x × m v + I w about the origin (kg m^2/s).
Vec3 angular_momentum(const ParticleStore& particles);
// Pairs with h < 0.
std::size_t contact_count(const PairForces& forces);

}  // namespace agglo
