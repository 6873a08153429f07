#include "agglo/engine/stability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "agglo/base/errors.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {

namespace {

constexpr int kSampleRadii = 9;
constexpr double kWall = -1.0;  // a neighbour "radius" that stands for a wall

std::vector<double> sample_radii(const SizeClasses& s) {
  std::vector<double> r;
  if (s.r_max <= s.r_min) return {s.r_min};
  for (int k = 0; k < kSampleRadii; ++k)
    r.push_back(s.r_min * std::pow(s.r_max / s.r_min, k / double(kSampleRadii - 1)));
  return r;
}

// Most contacts a sphere of radius r can have with neighbours of radius s (kWall: walls or larger).
int max_contacts(double r, double s) {
  if (s == kWall || s >= r) return kMaxContacts;
  const double cos_a = std::sqrt(1.0 - std::pow(s / (r + s), 2));
  const double cos_30 = std::sqrt(3.0) / 2.0;
  return static_cast<int>(std::floor(kMaxContacts * (1.0 - cos_30) / (1.0 - cos_a)));
}

double effective_mass(double m_i, double s, double density) {
  if (s == kWall) return m_i;
  const double m_j = sphere_mass(s, density);
  return m_i * m_j / (m_i + m_j);
}

std::string micro(double metres) {
  return fmt::format("{:.3g} µm", metres * 1e6);
}

// The damping limit of a sphere of radius r (its own mass m), the worst neighbour among
// `partners` (kWall for a wall), with the pair classes the damping law caps collected when
// `capped` is given.
struct DampingLimit {
  double dt = std::numeric_limits<double>::infinity();
  int contacts = 0;
};

DampingLimit damping_limit_of(const ContactParams& c, const SizeClasses& s,
                              const std::vector<double>& partners, double r, double m,
                              std::vector<CappedPairClass>* capped) {
  DampingLimit out;
  bool capping = false;  // whether the damping law can lower a dashpot below Table 1's gamma
  with_law<DampingLaws>(c.damping_law, [&]<class Damping>(Damping) { capping = Damping::caps; });
  for (double q : partners) {
    // The dashpots are the pair's own (its real m*), whatever mass the sphere is given.
    const double m_eff = effective_mass(sphere_mass(r, s.density), q, s.density);
    // The dashpots of the laws (laws/contact.hpp), as the kernels take them.
    Dashpots d{};
    with_contact_laws(c.normal_law, c.tangential_law,
                      [&]<class Normal, class Tangential>(Normal, Tangential) {
                        d = contact_dashpots<Normal, Tangential>(
                            c, q == kWall ? r : effective_radius(r, q), m_eff);
                      });
    const double gn = d.normal;
    const double gt = s.tangential ? d.tangential : 0.0;
    if (capped && capping && (gn < c.gamma_n || gt < c.gamma_t) && (q == kWall || q >= r))
      capped->push_back({r, q, gn, gt});
    // The bridges' lubrication adds its dashpot at h_min to the normal channel (walls are dry).
    const double gv =
        q == kWall ? 0.0
                   : lubrication_damping(lubrication_constants(c.laws[kBridgeViscosity], r, q));
    const int z = max_contacts(r, q);
    const double rate = z * std::max(gn + gv, kSphereTangentialMobility * gt) / m;
    const double limit = rate > 0.0 ? 2.0 / rate : std::numeric_limits<double>::infinity();
    if (limit < out.dt) out = {limit, z};
  }
  return out;
}

std::vector<double> partner_radii(const SizeClasses& s) {
  std::vector<double> partners = sample_radii(s);
  partners.push_back(kWall);
  return partners;
}

}  // namespace

StabilityLimits stability_limits(const ContactParams& c, const SizeClasses& s,
                                 double spring_safety) {
  StabilityLimits out;
  // The tangential channel counts whatever the friction: a friction sweep then runs every point
  // at the same step (at mu = 0 it carries no force, and the step is only smaller than needed).
  const std::vector<double> partners = partner_radii(s);
  out.dt_damping = std::numeric_limits<double>::infinity();
  for (double r : sample_radii(s)) {
    const DampingLimit d =
        damping_limit_of(c, s, partners, r, sphere_mass(r, s.density), &out.capped);
    if (d.dt < out.dt_damping) {
      out.dt_damping = d.dt;
      out.radius_damping = r;
      out.contacts_damping = d.contacts;
    }
  }
  const double r = s.r_min;
  const double m_eff = 0.5 * sphere_mass(r, s.density);
  // The laws' stiffness between two of the smallest spheres; where it grows with the overlap,
  // at an overlap of kStabilityOverlap R* (laws/contact.hpp). (At a wall R* and m* both double:
  // the same limit.)
  Stiffnesses stiffness{};
  with_contact_laws(
      c.normal_law, c.tangential_law, [&]<class Normal, class Tangential>(Normal, Tangential) {
        stiffness = reference_stiffness<Normal, Tangential>(c, effective_radius(r, r));
      });
  const double k_n = stiffness.normal, k_t = stiffness.tangential;
  const double k = s.tangential ? std::max(k_n, kSphereTangentialMobility * k_t) : k_n;
  out.dt_spring = spring_safety * std::sqrt(m_eff / k);
  out.spring_safety = spring_safety;
  out.radius_spring = r;
  out.stiffness_spring = k;
  return out;
}

StabilityLimits choose_time_step(const ContactParams& c, const SizeClasses& s,
                                 std::optional<double> requested, double dt_max,
                                 double spring_safety, bool scale_masses) {
  StabilityLimits out = stability_limits(c, s, spring_safety);
  out.mass_scaling = scale_masses;
  if (!requested) {
    out.automatic = true;
    out.dt = scale_masses ? std::min(dt_max, out.dt_spring)
                          : std::min({dt_max, kAutoDampingSafety * out.dt_damping, out.dt_spring});
    return out;
  }
  const double dt = *requested;
  const double viscosity = c.laws[kBridgeViscosity];
  const std::string ways_out =
      "Ways out: run.dt = \"auto\" (the largest stable step), a smaller run.dt, "
      "contact.damping = \"capped\" (gamma limited to 2 zeta sqrt(k m*) where it is overdamped) "
      "or contact.damping = \"ratio\"";
  if (!scale_masses && !(dt < out.dt_damping)) {
    throw InputError(fmt::format(
        "run.dt = {:g} s is unstable: the damping limit dt * sum(gamma)/m < 2 gives dt < {:.3g} s, "
        "set by particles of radius {} with up to {} contacts (contact.damping = \"{}\", "
        "gamma_n = {:g}, gamma_t = {:g} N s/m{}). {}{}; for agglo-compress alone (the "
        "packing keeps real masses), compress.mass_scaling = \"damping\" (the light spheres "
        "given the inertia that makes their dashpots stable)",
        dt, out.dt_damping, micro(out.radius_damping), out.contacts_damping,
        law_name<DampingLaws>(c.damping_law), c.gamma_n, c.gamma_t,
        viscosity > 0.0
            ? fmt::format(", the bridges' lubrication capillary.viscosity = {:g} Pa s", viscosity)
            : "",
        ways_out, viscosity > 0.0 ? ", or a smaller capillary.viscosity" : ""));
  }
  if (dt > out.dt_spring) {
    throw InputError(
        fmt::format("run.dt = {:g} s is too large: the spring limit dt <= {:g} sqrt(m*/k) "
                    "(run.spring_safety) gives {:.3g} s for "
                    "two particles of radius {} (k = {:g} N/m). {}",
                    dt, spring_safety, out.dt_spring, micro(out.radius_spring),
                    out.stiffness_spring, ways_out));
  }
  out.dt = dt;
  return out;
}

std::vector<double> damping_mass_scales(const ContactParams& c, const SizeClasses& s,
                                        const ParticleStore& particles, double dt,
                                        StabilityLimits& limits) {
  const std::vector<double> partners = partner_radii(s);
  std::vector<double> scale(particles.size(), 1.0);
  limits.mass_scale_max = 1.0;
  limits.mass_scaled_particles = 0;
  double total = 0, added = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    total += particles.mass(i);
    const double r = particles.radius[i];
    const DampingLimit d = damping_limit_of(c, s, partners, r, particles.mass(i), nullptr);
    // The damping limit grows with the mass: m s gives s times the limit.
    const double needed = dt / (kAutoDampingSafety * d.dt);
    if (needed > 1.0) {
      scale[i] = needed;
      added += (needed - 1.0) * particles.mass(i);
      limits.mass_scale_max = std::max(limits.mass_scale_max, needed);
      ++limits.mass_scaled_particles;
    }
  }
  limits.mass_added_fraction = total > 0.0 ? added / total : 0.0;
  return scale;
}

StabilityLimits StabilityLimits::from_json(const nlohmann::json& j) {
  StabilityLimits l;
  l.dt = j.at("dt").get<double>();
  l.automatic = j.at("dt_auto").get<bool>();
  l.dt_damping = j.at("dt_limit_damping").get<double>();
  l.radius_damping = j.at("dt_limit_damping_radius").get<double>();
  // Read from a checkpoint, so outside input: a JSON float converted to int out of its range would
  // be undefined behaviour, hence an integer is required.
  const nlohmann::json& contacts = j.at("dt_limit_damping_contacts");
  if (!contacts.is_number_integer() || contacts.get<std::int64_t>() < 0 ||
      contacts.get<std::int64_t>() > std::numeric_limits<int>::max())
    throw nlohmann::json::type_error::create(302, "dt_limit_damping_contacts: not a count",
                                             &contacts);
  l.contacts_damping = contacts.get<int>();
  l.dt_spring = j.at("dt_limit_spring").get<double>();
  l.radius_spring = j.at("dt_limit_spring_radius").get<double>();
  l.stiffness_spring = j.at("dt_limit_spring_stiffness").get<double>();
  // Records written before run.spring_safety existed used its default.
  l.spring_safety = j.value("dt_limit_spring_safety", kDefaultSpringSafety);
  // Records written before compress.mass_scaling existed had real masses.
  l.mass_scaling = j.value("mass_scaling", false);
  l.mass_scale_max = j.value("mass_scale_max", 1.0);
  l.mass_scaled_particles = j.value("mass_scaled_particles", std::uint64_t{0});
  l.mass_added_fraction = j.value("mass_added_fraction", 0.0);
  for (const nlohmann::json& k : j.at("capped_pair_classes")) {
    CappedPairClass c;
    c.radius_i = k.at("radius_i").get<double>();
    c.radius_j = k.at("radius_j").is_string() ? -1.0 : k.at("radius_j").get<double>();
    c.gamma_n = k.at("gamma_n").get<double>();
    c.gamma_t = k.at("gamma_t").get<double>();
    l.capped.push_back(c);
  }
  return l;
}

nlohmann::json StabilityLimits::to_json() const {
  nlohmann::json j;
  j["dt"] = dt;
  j["dt_auto"] = automatic;
  j["dt_limit_damping"] = dt_damping;
  j["dt_limit_damping_radius"] = radius_damping;
  j["dt_limit_damping_contacts"] = contacts_damping;
  j["dt_limit_spring"] = dt_spring;
  j["dt_limit_spring_radius"] = radius_spring;
  j["dt_limit_spring_stiffness"] = stiffness_spring;
  j["dt_limit_spring_safety"] = spring_safety;
  // Only where it is on: records of real-mass runs stay as they were.
  if (mass_scaling) {
    j["mass_scaling"] = true;
    j["mass_scale_max"] = mass_scale_max;
    j["mass_scaled_particles"] = mass_scaled_particles;
    j["mass_added_fraction"] = mass_added_fraction;
  }
  j["capped_pair_classes"] = nlohmann::json::array();
  for (const CappedPairClass& k : capped) {
    j["capped_pair_classes"].push_back(
        {{"radius_i", k.radius_i},
         {"radius_j", k.radius_j < 0 ? nlohmann::json("wall") : nlohmann::json(k.radius_j)},
         {"gamma_n", k.gamma_n},
         {"gamma_t", k.gamma_t}});
  }
  return j;
}

}  // namespace agglo
