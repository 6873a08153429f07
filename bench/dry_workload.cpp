// agglo-workload: the Agglo side of bench/compare-lammps, which runs one dry workload in Agglo and
// in LAMMPS and compares their speed and their physics.
//
//   agglo-workload prepare --input packing.xyzr --box XLO YLO ZLO XHI YHI ZHI --out W.data
//     gives every particle a seeded velocity uniform in +-speed per component and writes the set
//     as a LAMMPS data file (the one input both codes read, so they start from the same bits);
//   agglo-workload run --data W.data --steps N
//     runs N steps of the linear spring-dashpot law with tangential history (or, with --model
//     hertz, Hertz's normal force and Mindlin's tangential stiffness) inside six static walls on
//     the data file's box, and prints one JSON line with the timing of the stepping
//     alone (set-up excluded, as LAMMPS's "Loop time" excludes it); on request it dumps the forces
//     at step 0, per particle and per contact, and the state (with the forces) after K steps, at
//     full precision.
//
// The damping is given as a ratio zeta, per pair gamma = 2 zeta sqrt(k_n m*) (m* the particle's
// mass at a wall), for the normal and the tangential dashpot alike (damping = "ratio",
// docs/model.md#time-step-and-stability); zeta = 0 turns both off. Under Hertz and Mindlin the
// dashpots are constant (damping = "viscous"): --gamma, normal and tangential.
#include <algorithm>
#include <chrono>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <omp.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "cli.hpp"

using namespace agglo;

namespace {

struct PrepareOptions {
  std::string input, out;
  std::vector<double> box;  // xlo ylo zlo xhi yhi zhi (m)
  double speed = 0.05;      // bound of each velocity component (m/s)
  double density = 2600.0;  // (kg/m^3)
  std::uint64_t seed = 1;
};

struct RunOptions {
  std::string data;
  std::uint64_t steps = 20000;
  int threads = 0;                   // 0: OpenMP's default
  double k_n = 1000.0, k_t = 800.0;  // (N/m)
  double friction = 0.5;
  std::optional<double> wall_friction;  // default: friction
  double damping_ratio = 0.5;
  std::string model = "linear";                        // or "hertz": Hertz and Mindlin
  double youngs_modulus = 7e10, poisson_ratio = 0.25;  // (Pa), of Hertz and Mindlin
  double gamma = 0.0;                                  // their dashpots (N s/m)
  double dt = 1e-9;                                    // (s)
  std::optional<double> skin;                          // (m); default Simulation::default_skin
  std::string dump_forces, dump_contacts, dump_state;
  std::uint64_t dump_after = 0;
};

int prepare(const PrepareOptions& o) {
  if (o.box.size() != 6) throw InputError("--box takes six numbers: xlo ylo zlo xhi yhi zhi");
  ParticleStore p = io::read_xyzr(o.input, o.density);
  Random rng(o.seed);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double vx = rng.uniform(-o.speed, o.speed), vy = rng.uniform(-o.speed, o.speed),
                 vz = rng.uniform(-o.speed, o.speed);
    p.set_velocity(i, {vx, vy, vz});
  }
  const Box box{{o.box[0], o.box[1], o.box[2]}, {o.box[3], o.box[4], o.box[5]}};
  io::write_lammps_data(o.out, p, box,
                        fmt::format("agglo-workload: {} with velocities in +-{:g} m/s, seed {}",
                                    o.input, o.speed, o.seed));
  return 0;
}

ContactParams contact_params(const RunOptions& o) {
  ContactParams c;
  c.k_n = o.k_n;
  c.k_t = o.k_t;
  c.friction = o.friction;
  if (o.model == "hertz") {
    c.normal_law = law_index<NormalLaws>("hertz");
    c.tangential_law = law_index<TangentialLaws>("mindlin");
    c.laws.set(kYoungsModulus, o.youngs_modulus);
    c.laws.set(kPoissonRatio, o.poisson_ratio);
    c.damping_law = law_index<DampingLaws>("viscous");
    c.gamma_n = c.gamma_t = o.gamma;
  } else if (o.damping_ratio > 0.0) {
    c.damping_law = law_index<DampingLaws>("ratio");
    c.laws.set(kDampingRatio, o.damping_ratio);
  } else {
    c.damping_law = law_index<DampingLaws>("viscous");
    c.gamma_n = c.gamma_t = 0.0;
  }
  return c;
}

// The six faces of the box as static walls, normals pointing inwards.
void add_box_walls(Simulation& sim, const Box& box, double friction) {
  const char* names[3][2] = {{"x-", "x+"}, {"y-", "y+"}, {"z-", "z+"}};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      PlanarWall w;
      w.name = names[axis][side];
      w.point = side == 0 ? box.lo : box.hi;
      Vec3 n{};
      (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = side == 0 ? 1.0 : -1.0;
      w.normal = n;
      w.friction = friction;
      sim.add_wall(w);
    }
}

void dump_forces(const std::string& path, const ParticleStore& p) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# id fx fy fz tx ty tz\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], p.fx[i],
                         p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]);
  });
}

// Every contact (h < 0) with its normal n (from the particle towards its partner), its normal
// force f_n = f_e + f_d (repulsive positive) and its tangential force f_t on the partner: what a
// reader needs to see where two codes' conventions part.
void dump_contacts(const std::string& path, const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# kind id partner nx ny nz fn ftx fty ftz (partner: particle id, or wall index)\n";
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      if (!(f.gap[q] < 0.0)) continue;
      const Vec3 n{f.nx[q], f.ny[q], f.nz[q]};
      const Vec3 ft = f.force(q) - f.normal(q) * n;
      out << fmt::format("pair {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                         p.id[pairs.first[q]], p.id[pairs.second[q]], n.x, n.y, n.z, f.normal(q),
                         ft.x, ft.y, ft.z);
    }
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      const PlanarWall& wall = sim.walls()[w];
      const WallContacts& c = sim.wall_contacts()[w];
      const Vec3 n = -wall.normal;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (!(wall.gap(p.position(i), p.radius[i]) < 0.0)) continue;
        const Vec3 on_wall{c.force_x[i], c.force_y[i], c.force_z[i]};
        const double fn = dot(on_wall, n);
        const Vec3 ft = on_wall - fn * n;
        out << fmt::format("wall {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                           p.id[i], w, n.x, n.y, n.z, fn, ft.x, ft.y, ft.z);
      }
    }
  });
}

void dump_state(const std::string& path, const ParticleStore& p) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# id x y z vx vy vz wx wy wz fx fy fz tx ty tz\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << fmt::format(
          "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} "
          "{:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
          p.id[i], p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i],
          p.fx[i], p.fy[i], p.fz[i], p.tx[i], p.ty[i], p.tz[i]);
  });
}

std::size_t count_contacts(const PairForces& f, std::size_t& sliding) {
  std::size_t contacts = 0;
  sliding = 0;
  for (std::size_t q = 0; q < f.gap.size(); ++q)
    if (f.gap[q] < 0.0) {
      ++contacts;
      sliding += f.sliding[q];
    }
  return contacts;
}

int run(const RunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  io::LammpsData data = io::read_lammps_data(o.data);
  ParticleStore& p = data.particles;
  if (p.empty()) throw InputError(fmt::format("{}: no particles", o.data));
  // Neighbours in space become neighbours in memory, as LAMMPS's atom sorting does.
  p.permute(cell_order(p, 2.0 * p.max_radius()));

  const ContactParams params = contact_params(o);
  const double r0 = p.radius[0];
  const double density = p.mass(0) / (4.0 / 3.0 * std::numbers::pi * r0 * r0 * r0);
  // Refuses a step the damping or the springs cannot take (docs/model.md#time-step-and-stability),
  // before anything runs.
  const StabilityLimits limits = choose_time_step(
      params, SizeClasses{p.min_radius(), p.max_radius(), density, 0.0}, o.dt, o.dt);
  const double skin = o.skin ? *o.skin : Simulation::default_skin(p);
  Simulation sim(std::move(p), params, limits.dt, skin);
  add_box_walls(sim, data.box, o.wall_friction ? *o.wall_friction : o.friction);

  if (!o.dump_forces.empty()) dump_forces(o.dump_forces, sim.particles());
  if (!o.dump_contacts.empty()) dump_contacts(o.dump_contacts, sim);

  const std::uint64_t first = o.dump_state.empty() ? 0 : std::min(o.dump_after, o.steps);
  const auto start = std::chrono::steady_clock::now();
  sim.run(first);
  auto seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.dump_state.empty()) dump_state(o.dump_state, sim.particles());
  const auto resume = std::chrono::steady_clock::now();
  sim.run(o.steps - first);
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - resume).count();

  std::size_t sliding = 0;
  const std::size_t contacts = count_contacts(sim.pair_forces(), sliding);
  const double n = static_cast<double>(sim.particles().size());
  const nlohmann::json report = {
      {"particles", sim.particles().size()},
      {"steps", o.steps},
      {"seconds", seconds},
      {"particle_steps_per_second", seconds > 0 ? n * static_cast<double>(o.steps) / seconds : 0.0},
      {"threads", omp_get_max_threads()},
      {"dt", sim.dt()},
      {"skin", skin},
      {"pairs", sim.pairs().size()},
      {"pair_list_builds", sim.pairs().builds()},
      {"contacts_at_end", contacts},
      {"sliding_at_end", sliding},
  };
  fmt::print("{}\n", report.dump());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-workload: the Agglo side of bench/compare-lammps (a dry workload in six "
      "static walls, prepared once as a LAMMPS data file)"};
  cli.require_subcommand(1);

  PrepareOptions prep;
  CLI::App* p = cli.add_subcommand("prepare", "seeded velocities, written as a LAMMPS data file");
  p->add_option("--input", prep.input, "the particle set (.xyzr)")->required();
  p->add_option("--box", prep.box, "the walls' box: xlo ylo zlo xhi yhi zhi (m)")
      ->required()
      ->expected(6);
  p->add_option("--out", prep.out, "the LAMMPS data file to write")->required();
  p->add_option("--speed", prep.speed, "bound of each velocity component (m/s)")
      ->capture_default_str();
  p->add_option("--density", prep.density, "solid density (kg/m^3)")->capture_default_str();
  p->add_option("--seed", prep.seed, "seed of the velocities")->capture_default_str();

  RunOptions ro;
  CLI::App* r = cli.add_subcommand("run", "steps the workload and prints its timing as JSON");
  r->add_option("--data", ro.data, "the LAMMPS data file made by prepare")->required();
  r->add_option("--steps", ro.steps, "steps to run")->capture_default_str();
  r->add_option("--threads", ro.threads, "OpenMP threads (0: OMP_NUM_THREADS or all)")
      ->capture_default_str();
  r->add_option("--k-n", ro.k_n, "normal stiffness (N/m)")->capture_default_str();
  r->add_option("--k-t", ro.k_t, "tangential stiffness (N/m)")->capture_default_str();
  r->add_option("--friction", ro.friction, "particle friction mu")->capture_default_str();
  r->add_option("--wall-friction", ro.wall_friction, "wall friction (default: --friction)");
  r->add_option("--damping-ratio", ro.damping_ratio,
                "zeta of gamma = 2 zeta sqrt(k_n m*), normal and tangential; 0: no dashpots")
      ->capture_default_str();
  r->add_option("--model", ro.model,
                "\"linear\": the paper's springs; \"hertz\": Hertz and Mindlin, constant dashpots")
      ->check(CLI::IsMember({"linear", "hertz"}))
      ->capture_default_str();
  r->add_option("--youngs-modulus", ro.youngs_modulus, "E of --model hertz (Pa)")
      ->capture_default_str();
  r->add_option("--poisson-ratio", ro.poisson_ratio, "nu of --model hertz")->capture_default_str();
  r->add_option("--gamma", ro.gamma, "the dashpots of --model hertz, normal and tangential (N s/m)")
      ->capture_default_str();
  r->add_option("--dt", ro.dt, "time step (s)")->capture_default_str();
  r->add_option("--skin", ro.skin,
                "pair-list skin (m) (default: a tenth of the smallest diameter)");
  r->add_option("--dump-forces", ro.dump_forces,
                "write each particle's force and torque at step 0");
  r->add_option("--dump-contacts", ro.dump_contacts, "write every contact's forces at step 0");
  r->add_option("--dump-state", ro.dump_state, "write positions and velocities after --dump-after");
  r->add_option("--dump-after", ro.dump_after, "steps before --dump-state")->capture_default_str();

  return app::run_app("workload", argc, argv, cli, [&] {
    if (*p) return prepare(prep);
    return run(ro);
  });
}
