#pragma once
// The force network of one state by size class of pair, and the Rumpf-type strength it carries
// (docs/model.md#bond-network).
//
// Rumpf's estimate of a granule's tensile strength is Phi Z F / (pi d^2): the bonds per unit area
// of a section times the force each holds. Written as a sum over the bonds it is the isotropic part
// of the Love-Weber stress of the tensile bond forces alone,
//   sigma_R = Phi / (3 V_s) * sum over bonds in tension |f_n| l,
// V_s the solid volume and l the branch length; for equal spheres all holding F at l = d it is
// Rumpf's formula exactly. In units of sigma_c = gamma_s / <R> it splits into factors that can be
// compared one by one between two granules:
//   S_R = sigma_R / sigma_c = Phi * Z * x_t * <|f| l>_t / (gamma_s <R>^2) * g / (8 pi),
// Z = 2 pairs / particles (every pair that carries a force), x_t the fraction of those in tension,
// <|f| l>_t the mean over the bonds in tension and g = <R>^3 / <R^3> (1 for equal spheres; small
// when a few large spheres hold most of the volume). Phi is the granule's (its volume is not a
// property of the network), so S_R / Phi is what this measures.
#include <cstddef>
#include <vector>

namespace agglo {

// One pair that carries a force: its particles, its total normal force (elastic, dashpot and
// capillary; repulsion positive, so a pair in tension has normal_force < 0) and its branch length
// |x_j - x_i|.
struct NetworkPair {
  int i = 0, j = 0;
  double normal_force = 0.0;  // (N)
  double length = 0.0;        // (m)
};

// The pairs whose smaller particle is of class `small` and larger of class `large`
// (small <= large), or all pairs (small = large = -1).
struct PairClass {
  int small = -1, large = -1;
  std::size_t pairs = 0;
  std::size_t tensile = 0;          // pairs with normal_force < 0
  double tensile_force = 0.0;       // sum of |f_n| over them (N)
  double tensile_moment = 0.0;      // sum of |f_n| l over them (N m)
  double compressive_moment = 0.0;  // sum of f_n l over the others (N m)
  // sum over the pairs in tension of kappa sqrt(R_i R_j) (R_i + R_j): the moment they would carry
  // as touching spheres at the capillary law's largest force
  double touching_moment = 0.0;
};

struct BondNetwork {
  std::size_t particles = 0;
  double mean_radius = 0.0;         // number mean <R> (m)
  double mean_radius_cubed = 0.0;   // <R^3> (m^3)
  double solid_volume = 0.0;        // V_s (m^3)
  std::vector<double> class_edges;  // classes + 1 radii; class k holds [edge_k, edge_k+1), the
                                    // last class r_max too
  PairClass all;
  std::vector<PairClass> classes;  // (0,0), (0,1), ..., (0,K-1), (1,1), ... : K(K+1)/2 of them

  double coordination() const;      // Z = 2 pairs / particles
  double tension_fraction() const;  // x_t
  double size_factor() const;       // g = <R>^3 / <R^3>
  // S_R / Phi and each class's part of it (they add up to the whole)
  double rumpf_over_phi(const PairClass& c, double surface_tension) const;
};

// `classes` size classes of equal width in log R between the smallest and the largest radius (one
// class when all radii are equal). `kappa` is the capillary prefactor (N/m). Sums run in
// the order of `pairs`, so the same state gives the same bits. `kappa` = 0 leaves the touching
// moments 0 (a bridge law whose largest force is not kappa sqrt(R_i R_j)). Throws
// std::invalid_argument for a pair naming a particle outside `radius`, a radius that is not finite
// and > 0, or classes < 1.
BondNetwork bond_network(const std::vector<double>& radius, const std::vector<NetworkPair>& pairs,
                         int classes, double kappa);

}  // namespace agglo
