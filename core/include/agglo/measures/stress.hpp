#pragma once
// The internal (Love-Weber) stress of docs/model.md#stress, compression positive:
//   sigma = (1/V) [ sum over pairs f (x) l  +  sum over wall contacts f_w (x) r_w ],
// f the force on the pair's second particle, l = x_j - x_i the branch vector, f_w the force a
// particle exerts on a wall and r_w the vector from its centre to the contact point. Every pair
// that carries a force counts, liquid bonds at a distance included. In static equilibrium between
// two platens, sigma_zz V = F h exactly (h the platen gap).
#include <Eigen/Core>

#include "agglo/engine/stepper.hpp"

namespace agglo {

// V sigma (N m): the sum above, not yet divided by a volume, so callers can apply the volume they
// need (cylinder pi D^2 h / 4, sphere pi D^3 / 6). Summed in a fixed order.
Eigen::Matrix3d stress_moment(const Simulation& sim);

}  // namespace agglo
