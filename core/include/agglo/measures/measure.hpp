#pragma once
// Whole-scene measures that observers and tests read: energies, momenta, contact counts. Every sum
// is an ordered_sum, so the numbers are the same for any thread count.
#include <cstddef>
#include <vector>

#include "agglo/base/vec3.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/walls.hpp"

namespace agglo {

// Translational + rotational kinetic energy (J).
double kinetic_energy(const ParticleStore& particles);
// Sum of m v (kg m/s).
Vec3 linear_momentum(const ParticleStore& particles);
// Sum of x × m v + I w about the origin (kg m^2/s).
Vec3 angular_momentum(const ParticleStore& particles);
// Pairs with h < 0.
std::size_t contact_count(const PairForces& forces);

// A coordination number both ways (docs/model.md#coordination-numbers): links per particle over all
// particles, 2 L / N, and over the particles with at least two links (rattlers out), sum of their
// links / their count. `linked[p]` says whether pair p (first[p], second[p]) is a link.
struct Coordination {
  double all = 0;               // 2 links / particles
  double without_rattlers = 0;  // over particles with >= 2 links (0 when there are none)
  std::size_t rattlers = 0;     // particles with fewer than 2 links
};
template <class FirstIndex, class SecondIndex, class Linked>
Coordination coordination(std::size_t particles, std::size_t pairs, const FirstIndex& first,
                          const SecondIndex& second, Linked linked) {
  std::vector<int> links(particles, 0);
  std::size_t total = 0;
  for (std::size_t p = 0; p < pairs; ++p)
    if (linked(p)) {
      ++links[first[p]];
      ++links[second[p]];
      ++total;
    }
  Coordination c;
  std::size_t held = 0, counted = 0;
  for (const int l : links)
    if (l >= 2) {
      held += static_cast<std::size_t>(l);
      ++counted;
    }
  c.rattlers = particles - counted;
  c.all = particles > 0 ? 2.0 * static_cast<double>(total) / static_cast<double>(particles) : 0.0;
  c.without_rattlers = counted > 0 ? static_cast<double>(held) / static_cast<double>(counted) : 0.0;
  return c;
}

// The contact coordination (h < 0) of a set of particles at rest, both ways, from a fresh pair
// list (for a granule file, which carries no pair state).
Coordination contact_coordination(const ParticleStore& particles);

// The particles overlapping a horizontal wall (a platen) and the radius of the disc they cover:
// sqrt(2 <rho^2>), rho their distance in the x-y plane from their centroid (a full disc of radius
// a has <rho^2> = a^2 / 2). Summed in particle order, so the same for any thread count.
struct PlatenContact {
  std::size_t particles = 0;
  double radius = 0;  // (m); 0 without a contact
};
PlatenContact platen_contact(const ParticleStore& particles, const PlanarWall& platen);

}  // namespace agglo
