#pragma once
// Step 2 of the protocol (SPEC §4.2) and the granule's own measures (SPEC §4.4): the sphere cut
// from a packing that holds a given number of whole particles, and the packing fraction of a
// granule away from its loose outer layer.
#include <cstddef>
#include <string>

#include "agglo/particles.hpp"
#include "agglo/vec3.hpp"

namespace agglo {

// Volume of the intersection of a sphere of radius `big` and one of radius `small` whose centres
// are `distance` apart (the lens; the whole smaller sphere when inside, 0 when apart) (m^3).
double sphere_intersection_volume(double big, double small, double distance);

// Solid volume inside the sphere (centre, radius), particles cut by its surface counted by their
// exact lens, over the sphere's volume.
double packing_fraction_in_sphere(const ParticleStore& particles, Vec3 centre, double radius);

// The granule's diameter D (SPEC §4.2-4.4), one length used everywhere: its extent along the
// loading axis z, from the lowest to the highest particle surface, which is the initial platen
// gap h_0 of the compression (after its relaxation) and the D of sigma_zz = 4F / (pi D^2). The
// sphere the granule was cut with is another length (Extraction::radius, "cut_radius").
double granule_height(const ParticleStore& particles);

// The granule's measures of SPEC §4.4: the packing fraction inside the sphere of radius
// D/2 - d_max concentric with the particles' centroid (d_max the largest diameter present), D
// as above unless given (a compression measures in the sphere of its initial D throughout).
struct GranuleMeasures {
  Vec3 centre;                        // centroid of the particle centres (m)
  double diameter = 0;                // D (m)
  double packing_fraction = 0;        // inside the sphere of radius D/2 - d_max
  double packing_fraction_outer = 0;  // all solid over pi D^3 / 6
  double mean_radius = 0;             // number mean, sum r / N (m)
  double volume_mean_radius = 0;      // mean weighted by particle volume, sum r^4 / sum r^3 (m)
  double size_ratio = 0;              // largest over smallest diameter present
};
GranuleMeasures granule_measures(const ParticleStore& particles);
GranuleMeasures granule_measures(const ParticleStore& particles, double diameter);

struct Extraction {
  ParticleStore granule;  // recentred on the origin, at rest
  double radius = 0;      // of the cutting sphere (m)
  Vec3 centre;            // where it was cut, in the packing's frame (m)
};

// The sphere centred at the centre of the packing's bounding box that holds `count` whole
// particles (|x - c| + r <= R): the smallest such R, read exactly off the sorted values of
// |x - c| + r (what a bisection on R would converge to); the count must come within `tolerance`
// (relative) of the request. Throws InputError when the packing cannot give it: too few
// particles, or a sphere that would come within one largest diameter of the packing's walls
// (the bounding box).
Extraction extract_granule(const ParticleStore& packing, std::size_t count, double tolerance,
                           const std::string& origin);

}  // namespace agglo
