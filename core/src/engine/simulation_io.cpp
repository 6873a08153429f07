// Simulation::save and Simulation::load: the checkpoint payload of the engine's state.
//
// What is saved is what the next steps read: particles with their forces (the first half kick of
// the resumed run uses them), walls with their contact springs, the pair state keyed by pair, the
// liquid, the clock, the list's range and the positions of its last build. The pair list is
// rebuilt on load from those positions, so it holds the very pairs, in the very slots, of the
// uninterrupted run's list and is next rebuilt at the same step: every force, and every sum over
// the list's slots (the liquid audit's among them), is bitwise the uninterrupted run's.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "agglo/engine/stepper.hpp"
#include "agglo/io/binary.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {

namespace {

constexpr std::uint32_t kStateTag = 0x41534d38;  // "ASM8"
// Written before the pair list's reference positions were saved: the list is rebuilt from the
// current positions, so it may hold other out-of-reach pairs and be rebuilt at other steps than
// the uninterrupted run's (no force changes, but sums over the list's slots may round otherwise).
constexpr std::uint32_t kStateTagListFromPositions = 0x41534d37;  // "ASM7"
// Written before the kicks' mass scale (compress.mass_scaling) was saved: read with real masses.
constexpr std::uint32_t kStateTagRealMasses = 0x41534d36;  // "ASM6"
// Written before the damping laws owned zeta: contact.damping_ratio among the contact's numbers
// (read now with the law's range, > 0, which the configuration has always required).
constexpr std::uint32_t kStateTagFixedDampingRatio = 0x41534d35;  // "ASM5"
// Written before the laws' parameters were saved by name: c_lambda among the contact's numbers,
// eta after gamma_s, E and nu after the laws.
constexpr std::uint32_t kStateTagFixedLawFields = 0x41534d34;  // "ASM4"
// Written before the normal and tangential laws were saved: read as the paper's springs.
constexpr std::uint32_t kStateTagLinearOnly = 0x41534d33;  // "ASM3"
// Written before the bridge law, gamma_s and eta were saved as well: read as the paper's law
// (the only one then), without viscosity.
constexpr std::uint32_t kStateTagRichefeuOnly = 0x41534d32;  // "ASM2"

template <class F>
void each_field(ParticleStore& p, F f) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.inv_mass, &p.inv_inertia})
    f(*v);
}

void put_vec3(io::BinaryWriter& w, Vec3 v) {
  w.put(v.x);
  w.put(v.y);
  w.put(v.z);
}
Vec3 get_vec3(io::BinaryReader& r) {
  Vec3 v;
  v.x = r.get<double>();
  v.y = r.get<double>();
  v.z = r.get<double>();
  return v;
}

// Field by field, so no padding byte reaches the file: two identical runs write identical bytes.
// The laws' own parameters go by name (laws/law_parameter.hpp), so a law that brings one needs
// no change here.
void put_params(io::BinaryWriter& w, const ContactParams& c) {
  for (double v : {c.k_n, c.k_t, c.gamma_n, c.gamma_t, c.friction, c.kappa, c.contact_angle})
    w.put(v);
  w.put(static_cast<std::uint8_t>(c.damping_law));
  w.put(static_cast<std::uint8_t>(c.bridge_law));
  w.put(c.surface_tension);
  w.put(static_cast<std::uint8_t>(c.normal_law));
  w.put(static_cast<std::uint8_t>(c.tangential_law));
  const std::vector<const LawParameter*>& parameters = law_parameters();
  w.put<std::uint64_t>(parameters.size());
  for (const LawParameter* p : parameters) {
    w.put_string(p->name());
    w.put(c.laws[*p]);
  }
}

// A law parameter read from a checkpoint, checked against the range its law declares.
void read_law_parameter(io::BinaryReader& r, ContactParams& c, const LawParameter& p) {
  const double value = r.get<double>();
  if (!(std::isfinite(value) && p.admits(value)))
    throw InputError(fmt::format("{}: damaged ({} = {})", r.origin(), p.name(), value));
  c.laws.set(p, value);
}

// The parameters by name (ASM5, ASM6); one this build's laws do not declare is refused by name, one
// the file lacks (a checkpoint from before its law) keeps its default.
void read_named_law_parameters(io::BinaryReader& r, ContactParams& c) {
  const auto count = r.get<std::uint64_t>();
  if (count > 1000) throw InputError(r.origin() + ": damaged (law parameters)");
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::string name = r.get_string();
    const LawParameter* p = find_law_parameter(name);
    if (p == nullptr)
      throw InputError(
          fmt::format("{}: written with the law parameter {}, which no law of this build declares",
                      r.origin(), name));
    read_law_parameter(r, c, *p);
  }
}

ContactParams get_params(io::BinaryReader& r, std::uint32_t tag) {
  const bool named_parameters =
      tag == kStateTag || tag == kStateTagListFromPositions || tag == kStateTagRealMasses ||
      tag == kStateTagFixedDampingRatio;
  const bool with_bridge_law = tag != kStateTagRichefeuOnly;
  const bool with_contact_laws = named_parameters || tag == kStateTagFixedLawFields;
  ContactParams c;  // every law parameter at its default, until read
  const auto read_number = [&](double& v) {
    v = r.get<double>();
    if (!(std::isfinite(v) && v >= 0)) throw InputError(r.origin() + ": damaged (contact law)");
  };
  for (double* v : {&c.k_n, &c.k_t, &c.gamma_n, &c.gamma_t, &c.friction})
    read_number(*v);
  if (tag != kStateTag && tag != kStateTagListFromPositions && tag != kStateTagRealMasses)
    read_law_parameter(r, c, kDampingRatio);
  for (double* v : {&c.kappa, &c.contact_angle})
    read_number(*v);
  if (!named_parameters) read_law_parameter(r, c, kLambdaPrefactor);
  c.damping_law = r.get<std::uint8_t>();
  if (c.damping_law >= std::tuple_size_v<DampingLaws>)
    throw InputError(r.origin() + ": damaged (damping law)");
  c.bridge_law = 0;
  c.laws.set(kBridgeViscosity, 0.0);
  if (with_bridge_law) {
    c.bridge_law = r.get<std::uint8_t>();
    if (c.bridge_law >= kBridgeLawCount) throw InputError(r.origin() + ": damaged (bridge law)");
    c.surface_tension = r.get<double>();
    if (!(std::isfinite(c.surface_tension) && c.surface_tension >= 0))
      throw InputError(r.origin() + ": damaged (contact law)");
    if (!named_parameters) read_law_parameter(r, c, kBridgeViscosity);
  }
  c.normal_law = law_index<NormalLaws>(LinearNormal::name);
  c.tangential_law = law_index<TangentialLaws>(LinearTangential::name);
  if (with_contact_laws) {
    c.normal_law = r.get<std::uint8_t>();
    c.tangential_law = r.get<std::uint8_t>();
    if (c.normal_law >= std::tuple_size_v<NormalLaws> ||
        c.tangential_law >= std::tuple_size_v<TangentialLaws>)
      throw InputError(r.origin() + ": damaged (contact law)");
    if (!named_parameters) {
      read_law_parameter(r, c, kYoungsModulus);
      read_law_parameter(r, c, kPoissonRatio);
    }
  }
  if (named_parameters) read_named_law_parameters(r, c);
  return c;
}
void put_liquid_params(io::BinaryWriter& w, const LiquidParams& p) {
  w.put(static_cast<std::uint8_t>(p.mode));
  w.put(p.total_volume);
  w.put(static_cast<std::int64_t>(p.update_every));
  w.put(p.contact_angle);
}
LiquidParams get_liquid_params(io::BinaryReader& r) {
  LiquidParams p;
  const auto mode = r.get<std::uint8_t>();
  if (mode > static_cast<std::uint8_t>(LiquidMode::local))
    throw InputError(r.origin() + ": damaged (liquid mode)");
  p.mode = static_cast<LiquidMode>(mode);
  p.total_volume = r.get<double>();
  const auto every = r.get<std::int64_t>();
  if (every < 1 || every > INT32_MAX) throw InputError(r.origin() + ": damaged (liquid update)");
  p.update_every = static_cast<int>(every);
  p.contact_angle = r.get<double>();
  return p;
}

// A checkpoint's numbers are outside input once past the checksum (a file can be made by hand):
// the pair list's cell grid casts positions to cell indices and the liquid sorts gaps, so a NaN or
// infinity there would be undefined behaviour, not a clean refusal.
template <class V>
bool all_finite(const V& values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}
template <class V>
bool all_at_least(const V& values, double lo) {
  for (double v : values)
    if (!(v >= lo)) return false;
  return true;
}
void require(bool ok, const io::BinaryReader& r, const char* what) {
  if (!ok) throw InputError(r.origin() + ": damaged (" + what + ")");
}
bool finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

struct SimulationCodec {
  static void save(const Simulation& s, io::BinaryWriter& w) {
    w.put(kStateTag);
    ParticleStore& p = const_cast<ParticleStore&>(s.particles_);  // read only
    each_field(p, [&](auto& v) { w.put_vector(v); });
    w.put_vector(p.id);
    put_params(w, s.params_);
    w.put(s.dt_);
    w.put(s.skin_);
    w.put(s.range_);
    put_vec3(w, s.gravity_);
    w.put(s.time_);
    w.put(s.steps_);
    w.put(s.lost_bonds_);
    w.put_vector(s.mass_scale_);
    w.put<std::uint64_t>(s.walls_.size());
    for (std::size_t k = 0; k < s.walls_.size(); ++k) {
      const PlanarWall& wall = s.walls_[k];
      w.put_string(wall.name);
      put_vec3(w, wall.point);
      put_vec3(w, wall.normal);
      put_vec3(w, wall.velocity);
      w.put(wall.friction);
      put_vec3(w, wall.force);
      const WallContacts& c = s.wall_contacts_[k];
      for (const auto* v :
           {&c.spring_x, &c.spring_y, &c.spring_z, &c.force_x, &c.force_y, &c.force_z})
        w.put_vector(*v);
    }
    w.put_vector(pair_keys(s.pairs_));
    for (const auto* v :
         {&s.state_.spring_x, &s.state_.spring_y, &s.state_.spring_z, &s.state_.bond_volume})
      w.put_vector(*v);
    for (const auto* v : {&s.pairs_.reference_x(), &s.pairs_.reference_y(), &s.pairs_.reference_z()})
      w.put_vector(*v);
    w.put<std::uint8_t>(s.liquid_ ? 1 : 0);
    if (s.liquid_) {
      const LiquidBonds& l = *s.liquid_;
      put_liquid_params(w, l.params_);
      w.put_vector(l.free_);
      w.put(l.formed_);
      w.put(l.broken_);
      w.put(l.max_audit_error_);
      w.put(l.updates_);
    }
  }

  static std::unique_ptr<Simulation> load(io::BinaryReader& r) {
    const auto tag = r.get<std::uint32_t>();
    if (tag != kStateTag && tag != kStateTagListFromPositions && tag != kStateTagRealMasses &&
        tag != kStateTagFixedDampingRatio &&
        tag != kStateTagFixedLawFields && tag != kStateTagLinearOnly &&
        tag != kStateTagRichefeuOnly)
      throw InputError(r.origin() + ": damaged (no simulation state where one was expected)");
    ParticleStore p;
    each_field(p, [&](auto& v) { r.get_vector(v); });
    r.get_vector(p.id);
    const std::size_t n = p.radius.size();
    bool consistent = p.id.size() == n;
    each_field(p, [&](auto& v) { consistent = consistent && v.size() == n; });
    if (!consistent || n == 0)
      throw InputError(r.origin() + ": damaged (inconsistent particle arrays)");
    each_field(p, [&](auto& v) { require(all_finite(v), r, "non-finite particle state"); });
    require(all_at_least(p.radius, std::numeric_limits<double>::min()) &&
                all_at_least(p.inv_mass, std::numeric_limits<double>::min()) &&
                all_at_least(p.inv_inertia, std::numeric_limits<double>::min()),
            r, "particle radius or mass");
    const ParticleStore saved = p;
    const ContactParams params = get_params(r, tag);
    const auto dt = r.get<double>();
    const auto skin = r.get<double>();
    const auto range = r.get<double>();
    require(std::isfinite(dt) && dt > 0 && std::isfinite(skin) && skin > 0 &&
                std::isfinite(range) && range >= 0,
            r, "time step, skin or range");
    auto sim = std::make_unique<Simulation>(std::move(p), params, dt, skin);
    Simulation& s = *sim;
    s.range_ = range;
    s.gravity_ = get_vec3(r);
    s.time_ = r.get<double>();
    require(finite(s.gravity_) && std::isfinite(s.time_), r, "gravity or time");
    const auto steps = r.get<std::uint64_t>();
    s.lost_bonds_ = r.get<std::uint64_t>();
    if (tag == kStateTag || tag == kStateTagListFromPositions) {
      std::vector<double> scale;
      r.get_vector(scale, n);
      if (!scale.empty() && scale.size() != n)
        throw InputError(r.origin() + ": damaged (mass scale arrays)");
      require(all_finite(scale) && all_at_least(scale, 1.0), r, "mass scale");
      s.set_mass_scale(std::move(scale));  // before the clock is set: a scene not yet stepped
    }
    s.steps_ = steps;
    const auto walls = r.get<std::uint64_t>();
    if (walls > 64) throw InputError(r.origin() + ": damaged (wall count)");
    for (std::uint64_t k = 0; k < walls; ++k) {
      PlanarWall wall;
      wall.name = r.get_string();
      wall.point = get_vec3(r);
      wall.normal = get_vec3(r);
      wall.velocity = get_vec3(r);
      wall.friction = r.get<double>();
      wall.force = get_vec3(r);
      require(finite(wall.point) && finite(wall.normal) && finite(wall.velocity) &&
                  std::isfinite(wall.friction) && finite(wall.force),
              r, "non-finite wall");
      WallContacts c;
      for (auto* v : {&c.spring_x, &c.spring_y, &c.spring_z, &c.force_x, &c.force_y, &c.force_z}) {
        r.get_vector(*v);
        if (v->size() != n) throw InputError(r.origin() + ": damaged (wall contact arrays)");
        require(all_finite(*v), r, "non-finite wall contact");
      }
      s.walls_.push_back(std::move(wall));
      s.wall_contacts_.push_back(std::move(c));
    }
    std::vector<std::uint64_t> keys;
    r.get_vector(keys);
    PairState state;
    for (auto* v : {&state.spring_x, &state.spring_y, &state.spring_z, &state.bond_volume}) {
      r.get_vector(*v);
      if (v->size() != keys.size()) throw InputError(r.origin() + ": damaged (pair state arrays)");
      require(all_finite(*v), r, "non-finite pair state");
    }
    require(all_at_least(state.bond_volume, 0.0), r, "negative bond volume");
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const std::uint64_t i = keys[k] >> 32, j = keys[k] & 0xffffffffULL;
      if (i >= j || j >= n || (k > 0 && keys[k - 1] >= keys[k]))
        throw InputError(r.origin() + ": damaged (pair keys)");
    }
    if (tag == kStateTag) {
      ParticleStore at_build = s.particles_;
      for (auto* v : {&at_build.x, &at_build.y, &at_build.z}) {
        r.get_vector(*v);
        if (v->size() != n) throw InputError(r.origin() + ": damaged (pair list positions)");
        require(all_finite(*v), r, "non-finite pair list positions");
      }
      s.pairs_.build(at_build, s.range_, s.skin_);
    } else {
      s.pairs_.build(s.particles_, s.range_, s.skin_);
    }
    s.state_ = std::move(state);
    s.state_.carry_over(keys, s.pairs_);
    if (r.get<std::uint8_t>() != 0) {
      const LiquidParams lp = get_liquid_params(r);
      auto liquid = std::make_unique<LiquidBonds>(lp);
      r.get_vector(liquid->free_);
      if (liquid->free_.size() != n) throw InputError(r.origin() + ": damaged (free liquid)");
      require(all_finite(liquid->free_) && all_at_least(liquid->free_, 0.0) &&
                  std::isfinite(lp.total_volume) && lp.total_volume >= 0 &&
                  std::isfinite(lp.contact_angle),
              r, "liquid volumes");
      liquid->formed_ = r.get<std::uint64_t>();
      liquid->broken_ = r.get<std::uint64_t>();
      liquid->max_audit_error_ = r.get<double>();
      liquid->updates_ = r.get<std::uint64_t>();
      s.liquid_ = std::move(liquid);
    }
    // The constructor primed forces; the saved ones are what the next half kick must use.
    s.particles_ = saved;
    // Per-pair forces for observers, evaluated on a copy so the saved springs stay untouched.
    PairState scratch = s.state_;
    s.evaluate_pair_forces(scratch, 0.0);
    return sim;
  }
};

void Simulation::save(io::BinaryWriter& out) const {
  SimulationCodec::save(*this, out);
}

std::unique_ptr<Simulation> Simulation::load(io::BinaryReader& in) {
  return SimulationCodec::load(in);
}

}  // namespace agglo
