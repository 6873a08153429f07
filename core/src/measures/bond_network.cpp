#include "agglo/measures/bond_network.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace agglo {

namespace {

void add_pair(PairClass& c, const NetworkPair& p, double touching) {
  ++c.pairs;
  if (p.normal_force < 0.0) {
    ++c.tensile;
    c.tensile_force += -p.normal_force;
    c.tensile_moment += -p.normal_force * p.length;
    c.touching_moment += touching;
  } else {
    c.compressive_moment += p.normal_force * p.length;
  }
}

}  // namespace

double BondNetwork::coordination() const {
  return particles ? 2.0 * static_cast<double>(all.pairs) / static_cast<double>(particles) : 0.0;
}

double BondNetwork::tension_fraction() const {
  return all.pairs ? static_cast<double>(all.tensile) / static_cast<double>(all.pairs) : 0.0;
}

double BondNetwork::size_factor() const {
  return mean_radius_cubed > 0.0 ? std::pow(mean_radius, 3) / mean_radius_cubed : 0.0;
}

double BondNetwork::rumpf_over_phi(const PairClass& c, double surface_tension) const {
  if (solid_volume <= 0.0 || surface_tension <= 0.0) return 0.0;
  return c.tensile_moment * mean_radius / (3.0 * surface_tension * solid_volume);
}

BondNetwork bond_network(const std::vector<double>& radius, const std::vector<NetworkPair>& pairs,
                         int classes, double kappa) {
  if (classes < 1) throw std::invalid_argument("bond_network: at least one size class");
  BondNetwork net;
  net.particles = radius.size();
  if (radius.empty()) {
    net.class_edges = {0.0, 0.0};
    net.classes.push_back({0, 0});
    if (!pairs.empty()) throw std::invalid_argument("bond_network: pairs without particles");
    return net;
  }
  double sum_r = 0.0, sum_r3 = 0.0;
  for (double r : radius) {
    if (!(std::isfinite(r) && r > 0.0))
      throw std::invalid_argument("bond_network: every radius must be finite and > 0");
    sum_r += r;
    sum_r3 += r * r * r;
  }
  const double n = static_cast<double>(radius.size());
  net.mean_radius = sum_r / n;
  net.mean_radius_cubed = sum_r3 / n;
  net.solid_volume = 4.0 / 3.0 * std::numbers::pi * sum_r3;

  const auto [lo, hi] = std::minmax_element(radius.begin(), radius.end());
  const double r_min = *lo, r_max = *hi;
  const int k = r_max > r_min ? classes : 1;
  const double span = std::log(r_max / r_min);
  for (int e = 0; e <= k; ++e)
    net.class_edges.push_back(e == k ? r_max : r_min * std::exp(span * e / k));
  const auto class_of = [&](double r) {
    if (k == 1) return 0;
    return std::clamp(static_cast<int>(std::floor(k * std::log(r / r_min) / span)), 0, k - 1);
  };
  for (int a = 0; a < k; ++a)
    for (int b = a; b < k; ++b)
      net.classes.push_back({a, b});

  for (const NetworkPair& p : pairs) {
    if (p.i < 0 || p.j < 0 || static_cast<std::size_t>(p.i) >= radius.size() ||
        static_cast<std::size_t>(p.j) >= radius.size())
      throw std::invalid_argument("bond_network: a pair names a particle outside the set");
    const double ri = radius[static_cast<std::size_t>(p.i)];
    const double rj = radius[static_cast<std::size_t>(p.j)];
    const int a = std::min(class_of(ri), class_of(rj)), b = std::max(class_of(ri), class_of(rj));
    const double touching = kappa * std::sqrt(ri * rj) * (ri + rj);
    add_pair(net.all, p, touching);
    add_pair(net.classes[static_cast<std::size_t>(a * k - a * (a - 1) / 2 + (b - a))], p, touching);
  }
  return net;
}

}  // namespace agglo
