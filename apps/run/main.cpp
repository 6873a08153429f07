// agglo-run: one parameter point from scratch, pack -> extract -> compress (docs/model.md), or
// pack -> extract -> impact with run.experiment = "impact", into
//   DIR/pack/      packing.xyzr, pack.json
//   DIR/granule/   granule.xyzr, granule.json
//   DIR/compress/  run.json, series.csv, summary.json, final.xyzr, checkpoint/
//   DIR/impact/    the same and fragments.csv, vtk/ (run.experiment = "impact")
// Each stage runs the stage's own app with the resolved configuration (DIR/config.toml). A stage
// whose outputs are already there for the same inputs (the configuration keys it reads, seed
// included: DIR/<stage>/inputs.toml) is reused; a compression interrupted by a signal resumes from
// its checkpoint; a finished one is left as it is. SIGINT/SIGTERM reach the running stage, which
// checkpoints; agglo-run then exits with its code.
//
// --keep-granule takes DIR/pack and DIR/granule as they are, whatever configuration made them, and
// compresses under this one: agglo-study's variants (a convergence study) compress the same
// granules under other settings of the compression, some of which (the damping, the time step)
// the packing reads too.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/laws/damping.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "agglo/setup/run_summary.hpp"
#include "cli.hpp"
#include "folder_lock.hpp"

extern char** environ;

using namespace agglo;
namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_child = 0;
volatile std::sig_atomic_t g_signal = 0;
extern "C" void forward_signal(int s) {
  g_signal = s;
  if (g_child > 0) ::kill(static_cast<pid_t>(g_child), s);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return in ? s.str() : std::string();
}

// Every line of `text` as a TOML comment.
std::string commented(const std::string& text) {
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    out += "# " + line + "\n";
  return out;
}

// The configuration keys each stage reads, as TOML: equal text means the same inputs.
Config pack_keys(const Config& c) {
  Config k;
  k.study = no_study();
  k.particles = c.particles;
  k.contact = c.contact;
  // agglo-pack compacts with pack.friction in place of contact.friction
  // (core/src/experiments/packing.cpp), so the particle friction is no input of the packing: the
  // points of a study that differ only in friction then share one packing and granule
  // (docs/model.md#studies).
  k.contact.friction = ContactConfig{}.friction;
  // The packing's dashpots are the damping law's, zeta included; the other laws' parameters are
  // not its inputs (it compacts with the paper's springs and no bridge).
  k.law_parameters.set(kDampingRatio, c.law_parameters[kDampingRatio]);
  k.pack = c.pack;
  k.run.seed = c.run.seed;
  k.run.dt = c.run.dt;
  k.run.dt_max = c.run.dt_max;
  k.run.spring_safety = c.run.spring_safety;
  return k;
}
std::string pack_inputs(const Config& c) {
  return to_toml(pack_keys(c));
}
std::string granule_inputs(const Config& c) {
  Config k = pack_keys(c);
  k.granule = c.granule;
  return to_toml(k);
}
std::string compress_inputs(const Config& c) {
  Config k = c;
  k.run.threads = 0;  // results are the same bits for any thread count
  k.study = no_study();
  k.slurm = SlurmConfig{};
  return to_toml(k);
}

bool reusable(const fs::path& stage, const std::string& inputs,
              std::initializer_list<const char*> outputs) {
  if (!same_configuration_text(read_text(stage / "inputs.toml"), inputs)) return false;
  for (const char* f : outputs)
    if (!fs::exists(stage / f)) return false;
  return true;
}

// Runs one app to its end; returns its exit code (128 + signal if it was killed).
int run_stage(const fs::path& app, const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  std::string program = app.string();
  argv.push_back(program.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  if (!quiet) {
    std::string line = program;
    for (const std::string& a : args)
      line += " " + a;
    fmt::print(stderr, "agglo-run: {}\n", line);
  }
  pid_t pid = 0;
  if (::posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw RunError(fmt::format("cannot start {}", program));
  g_child = pid;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  g_child = 0;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

// The same for an impact.
void print_impact_outcome(const fs::path& out) {
  const fs::path impact = out / "impact";
  const nlohmann::json s = nlohmann::json::parse(read_text(impact / "summary.json"));
  fmt::print("agglo-run: done, in {}/\n", out.string());
  fmt::print("  impact        {} m/s at {} degrees: {} ({}), damage ratio {:.4g}\n",
             s["impact_velocity"].get<double>(), s["impact_angle"].get<double>(),
             s["regime"].get<std::string>(), s["end"].get<std::string>(),
             s["damage_ratio"].get<double>());
  fmt::print("  fragments     {} ({} fines), the largest {:.4g} of the mass; captured {:.4g}\n",
             s["fragments"].get<std::size_t>(), s["fines"].get<std::size_t>(),
             s["largest_fragment_mass_fraction"].get<double>(), s["capture_ratio"].get<double>());
  fmt::print("  results       {0}/summary.json, {0}/series.csv, {0}/fragments.csv\n",
             impact.string());
  fmt::print("  picture       agglo-render {}/vtk --colour fragment --out {}/fragments.png\n",
             impact.string(), out.string());
}

// What a user looks at first: the point's headline numbers and where its files are.
void print_outcome(const fs::path& out) {
  const fs::path compress = out / "compress";
  // A damaged summary is an error here (nlohmann's parse throws), not a line of NaNs.
  const RunSummary s =
      RunSummary::from_json(nlohmann::json::parse(read_text(compress / "summary.json")));
  fmt::print("agglo-run: done, in {}/\n", out.string());
  fmt::print("  peak stress   sigma_p/sigma_c = {:.4g} at strain {:.4g}{}\n", s.peak_stress_ratio,
             s.peak_strain, s.peak_found ? "" : " (no peak: the stress was still rising)");
  fmt::print(
      "  granule       {} particles, D = {:.4g} um, packing fraction {:.4f}, wet "
      "coordination {:.3f}\n",
      s.particles, 1e6 * s.diameter, s.packing_fraction, s.wet_coordination);
  fmt::print("  results       {0}/summary.json, {0}/series.csv, {0}/run.json\n", compress.string());
  fmt::print("  stages        {}/ (packing), {}/ (granule)\n", (out / "pack").string(),
             (out / "granule").string());
  const fs::path vtk = compress / "vtk";
  if (fs::exists(vtk / "particles.pvd")) {
    fmt::print("  ParaView      paraview {0}/particles.pvd {0}/contacts.pvd {0}/platens.pvd\n",
               vtk.string());
    fmt::print("  picture       agglo-render {} --out {}/force_chains.png\n", vtk.string(),
               out.string());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-run: pack, extract and compress (or throw at a wall: run.experiment) one parameter "
      "point (docs/model.md)"};
  app::CommonOptions common;
  common.out_dir = "out/run";
  app::add_common_options(cli, common);
  bool keep_granule = false;
  cli.add_flag("--keep-granule", keep_granule,
               "compress the granule already in DIR/granule (and its DIR/pack) as it is, "
               "whatever configuration made it");
  bool config_reference = false;
  cli.add_flag("--config-reference", config_reference,
               "print every configuration key with its default, range and meaning (Markdown: "
               "docs/config.md) and exit");
  return app::run_app("run", argc, argv, cli, [&]() -> int {
    if (config_reference) {
      fmt::print("{}", agglo::config_reference());
      return 0;
    }
    const Config config = app::resolve_config(common);
    // Known from the configuration: refused before the packing runs, not after it.
    check_granule_fits(static_cast<std::size_t>(config.granule.particles),
                       static_cast<std::size_t>(config.pack.particles), config.particles.d_max,
                       {config.particles.size_ratio});
    check_memory(
        std::max(memory_estimate(static_cast<std::size_t>(config.pack.particles), false),
                 memory_estimate(static_cast<std::size_t>(config.granule.particles), true)),
        fmt::format("pack.particles = {} (and granule.particles = {})", config.pack.particles,
                    config.granule.particles));
    const fs::path out = common.out_dir;
    const fs::path apps = fs::canonical("/proc/self/exe").parent_path();
    const bool impact = config.run.experiment == Experiment::impact;
    // The last stage: its app and folder.
    const char* last_app = impact ? "agglo-impact" : "agglo-compress";
    const char* last_name = impact ? "impact" : "compression";
    for (const char* name : {"agglo-pack", "agglo-extract", last_app})
      if (!fs::exists(apps / name))
        throw RunError(fmt::format("{} not found beside agglo-run in {}", name, apps.string()));
    const app::FolderLock lock(out, common.quiet);
    const fs::path resolved = out / "config.toml";
    io::write_file_atomically(resolved.string(), [&](std::ostream& s) { s << to_toml(config); });

    std::signal(SIGINT, forward_signal);
    std::signal(SIGTERM, forward_signal);
    std::vector<std::string> shared = {"--config", resolved.string()};
    if (common.threads) shared.insert(shared.end(), {"--threads", std::to_string(*common.threads)});
    if (common.quiet) shared.push_back("--quiet");
    const auto stage = [&](const char* app, const fs::path& dir, std::vector<std::string> args,
                           const std::string& inputs) {
      fs::create_directories(dir);
      fs::remove(dir / "inputs.toml");
      args.insert(args.end(), shared.begin(), shared.end());
      args.insert(args.end(), {"--out", dir.string()});
      const int code = run_stage(apps / app, args, common.quiet);
      if (code != 0) return code;
      io::write_file_atomically((dir / "inputs.toml").string(),
                                [&](std::ostream& s) { s << inputs; });
      return 0;
    };

    const fs::path pack = out / "pack", granule = out / "granule",
                   compress = out / (impact ? "impact" : "compress");
    const std::string pack_key = pack_inputs(config), granule_key = granule_inputs(config);
    // A kept granule is an input of the compression too: a new one (the study's reference
    // redone) makes the compression run again.
    const std::string compress_key =
        compress_inputs(config) + (keep_granule
                                       ? "\n# the granule kept (--keep-granule), made from:\n" +
                                             commented(read_text(granule / "inputs.toml"))
                                       : std::string());
    bool fresh = false;
    if (keep_granule) {
      for (const fs::path& f :
           {pack / "inputs.toml", granule / "inputs.toml", granule / "granule.xyzr"})
        if (!fs::exists(f))
          throw RunError(
              fmt::format("--keep-granule: {} is missing: no finished granule to keep "
                          "(run agglo-run without --keep-granule first)",
                          f.string()));
      if (!common.quiet)
        fmt::print(stderr, "agglo-run: keeping the granule in {} as it is\n", granule.string());
    } else if (!reusable(pack, pack_key, {"packing.xyzr", "pack.json"})) {
      if (const int code = stage("agglo-pack", pack, {}, pack_key)) return code;
      fresh = true;
    } else if (!common.quiet) {
      fmt::print(stderr, "agglo-run: reusing the packing in {}\n", pack.string());
    }
    if (!keep_granule &&
        (fresh || !reusable(granule, granule_key, {"granule.xyzr", "granule.json"}))) {
      if (const int code = stage("agglo-extract", granule,
                                 {"--input", (pack / "packing.xyzr").string()}, granule_key))
        return code;
      fresh = true;
    } else if (!keep_granule && !common.quiet) {
      fmt::print(stderr, "agglo-run: reusing the granule in {}\n", granule.string());
    }

    const bool same =
        !fresh && same_configuration_text(read_text(compress / "inputs.toml"), compress_key);
    if (same && fs::exists(compress / "summary.json")) {
      if (!common.quiet)
        fmt::print(stderr, "agglo-run: the {} in {} is already done\n", last_name,
                   compress.string());
    } else if (same && fs::exists(compress / "checkpoint/state.ckpt")) {
      std::vector<std::string> args = {"--resume", compress.string()};
      if (common.threads) args.insert(args.end(), {"--threads", std::to_string(*common.threads)});
      if (common.quiet) args.push_back("--quiet");
      if (const int code = run_stage(apps / last_app, args, common.quiet)) return code;
    } else {
      fs::remove_all(compress);
      fs::create_directories(compress);
      // Written first: an interrupted compression is then resumed, not restarted.
      io::write_file_atomically((compress / "inputs.toml").string(),
                                [&](std::ostream& s) { s << compress_key; });
      std::vector<std::string> args = {"--granule", (granule / "granule.xyzr").string()};
      args.insert(args.end(), shared.begin(), shared.end());
      args.insert(args.end(), {"--out", compress.string()});
      if (const int code = run_stage(apps / last_app, args, common.quiet)) return code;
    }
    if (!common.quiet) impact ? print_impact_outcome(out) : print_outcome(out);
    return g_signal != 0 ? 128 + g_signal : 0;
  });
}
