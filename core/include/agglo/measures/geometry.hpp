#pragma once
// Exact volumes of the pieces of spheres that the packing measures count: a cap, and the part of a
// sphere inside an axis-aligned box (the lens two spheres share is granule.hpp's
// sphere_intersection_volume). Lengths in m, volumes m^3.
#include "agglo/base/vec3.hpp"
#include "agglo/experiments/box.hpp"

namespace agglo {

// Volume of a sphere of radius r (m^3).
double sphere_volume(double r);

// Cap of height h of a sphere of radius r: pi h^2 (3 r - h) / 3, h clamped to [0, 2 r].
double sphere_cap_volume(double r, double h);

// The part of the sphere (centre, radius) inside `box`. Exact up to the quadrature of one
// integral (error below 1e-7 of the sphere's volume, checked against caps, slabs and octants):
// the area of the disc cut from the sphere at height z inside the box's rectangle is closed-form,
// and it is integrated over z by Gauss-Legendre between the heights where that area changes form.
double sphere_box_volume(Vec3 centre, double radius, const Box& box);

}  // namespace agglo
