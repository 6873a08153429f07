#pragma once
// Step 2 of the protocol (docs/model.md#granule-extraction) and the granule's own measures
// (docs/model.md#measures): the sphere cut from a packing that holds a given number of whole
// particles, and the packing fraction of a granule away from its loose outer layer.
#include <cstddef>
#include <string>
#include <vector>

#include "agglo/base/vec3.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {

// Volume of the intersection of a sphere of radius `big` and one of radius `small` whose centres
// are `distance` apart (the lens; the whole smaller sphere when inside, 0 when apart) (m^3).
double sphere_intersection_volume(double big, double small, double distance);

// Solid volume inside the sphere (centre, radius), particles cut by its surface counted by their
// exact lens, over the sphere's volume.
double packing_fraction_in_sphere(const ParticleStore& particles, Vec3 centre, double radius);

// The granule's diameter D (docs/model.md#granule-extraction), one length used everywhere: its
// extent along the loading axis z, from the lowest to the highest particle surface, which is the
// initial platen gap h_0 of the compression (after its relaxation) and the D of
// sigma_zz = 4F / (pi D^2). The sphere the granule was cut with is another length
// (Extraction::radius, "cut_radius").
double granule_height(const ParticleStore& particles);

// The granule's measures (docs/model.md#packing-fraction): the packing fraction inside the sphere
// of radius D/2 - d_max concentric with the particles' centroid (d_max the largest diameter
// present), D as above unless given (a compression measures in the sphere of its initial D
// throughout).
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

// Whether a granule of `granule_particles` can be cut from a packing of `packing_particles` of
// the size distribution (d_max, size_ratio) one d_max from its walls, judged before anything
// runs. The model: the box holds its particles at a packing fraction of 0.62 (its wall layer
// included), the cut sphere holds the whole particles of a core at 0.64 plus a shell one
// volume-mean radius thick that a cut of whole particles leaves out. Checked on real cuts (a
// 60-particle granule from 500 at size ratio 2: radius 19.7 um and half-width 26.6 um, the model
// 19.6 and 26.0; quick.toml's 800 from 7000 at size ratio 5: about 12 um of clearance, the model
// 11.8), it errs towards refusing by about 1 um.
struct GranuleFit {
  double granule_radius = 0;  // expected radius of the cut sphere (m)
  double room = 0;            // expected half-width of the packing box (m)
  double needed = 0;          // granule_radius + d_max (m)
  bool fits = false;
  std::size_t smallest_packing = 0;  // fewest packing particles that fit (rounded up to 100)
};
GranuleFit granule_fit(std::size_t granule_particles, std::size_t packing_particles, double d_max,
                       double size_ratio);

// Throws InputError naming pack.particles, granule.particles and the smallest pack.particles that
// fits, for the first size ratio in `size_ratios` at which the granule cannot fit.
void check_granule_fits(std::size_t granule_particles, std::size_t packing_particles, double d_max,
                        const std::vector<double>& size_ratios);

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
