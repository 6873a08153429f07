// agglo-impact: one wet granule thrown at a rigid wall (docs/model.md#impact-test).
//   agglo-impact --granule granule.xyzr --config ... --out DIR
//   agglo-impact --resume DIR            (continues from DIR/checkpoint/, bitwise)
// Writes run.json, series.csv, summary.json, fragments.csv, final.xyzr, checkpoint/ and vtk/
// (the state at launch, every impact.vtk_every steps, the end) into DIR. SIGINT/SIGTERM write a
// checkpoint and exit with 130/143.
#include <omp.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/version.hpp"
#include "agglo/experiments/impact.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/checkpoint.hpp"
#include "agglo/io/vtk_writer.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "agglo/setup/speed_notes.hpp"
#include "cli.hpp"
#include "folder_lock.hpp"
#include "progress.hpp"
#include "run_files.hpp"

using namespace agglo;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) {
  g_signal = s;
}

constexpr const char* kKind = "agglo-impact";

using app::checkpoint_path;
using app::write_json;

void write_series(const std::string& dir, const ImpactTest& test) {
  io::write_file_atomically(dir + "/series.csv", [&](std::ostream& s) {
    s << impact_series_header() << "\n";
    for (const ImpactRow& r : test.series())
      s << impact_series_line(r) << "\n";
  });
}

nlohmann::json run_json(const ImpactTest& test, int threads) {
  return {{"app", kKind},
          {"version", std::string(agglo::version())},
          {"commit", std::string(agglo::commit())},
          {"seed", test.config().run.seed},
          {"threads", threads},
          {"particles", test.simulation().particles().size()},
          {"wall_seconds", test.wall_seconds()},
          {"protocol", test.protocol_json()},
          {"config_toml", to_toml(test.config())}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"agglo-impact: throws a wet granule at a rigid wall (docs/model.md#impact-test)"};
  app::CommonOptions common;
  common.out_dir = "out/impact";
  std::string granule_file, resume_dir;
  cli.add_option("--granule", granule_file, "granule particle set (.xyzr) to throw");
  cli.add_option("--resume", resume_dir, "continue the run in DIR from its last checkpoint");
  app::add_common_options(cli, common);
  return app::run_app("impact", argc, argv, cli, [&]() -> int {
    std::unique_ptr<ImpactTest> test;
    std::string out = common.out_dir;
    std::optional<app::FolderLock> lock;
    if (!resume_dir.empty()) {
      if (!granule_file.empty()) throw InputError("--resume and --granule exclude each other");
      if (!common.config_files.empty() || !common.overrides.empty())
        throw InputError(
            "--resume continues with the configuration in its checkpoint: drop --config and --set");
      out = resume_dir;
      lock.emplace(out, common.quiet);
      const std::string path = checkpoint_path(out);
      test = ImpactTest::load(io::read_checkpoint(path, kKind), "checkpoint " + path);
    } else {
      const Config config = app::resolve_config(common);
      if (granule_file.empty()) throw InputError("--granule FILE is required (or --resume DIR)");
      ParticleStore granule = io::read_xyzr(granule_file, config.particles.density);
      check_memory(memory_estimate(granule.size(), true),
                   fmt::format("{} ({} particles)", granule_file, granule.size()));
      test = std::make_unique<ImpactTest>(config, std::move(granule));
      lock.emplace(out, common.quiet);
    }
    const Config& config = test->config();
    if (!common.quiet)
      for (const std::string& n : slow_setting_notes(config, true, false))
        fmt::print(stderr, "agglo-impact: note: {}\n", n);
    int threads = config.run.threads;
    if (common.threads) threads = *common.threads;
    if (threads > 0) omp_set_num_threads(threads);
    threads = omp_get_max_threads();
    std::filesystem::create_directories(out + "/checkpoint");
    if (const std::size_t stale = io::remove_abandoned_temporaries(out); stale > 0 && !common.quiet)
      fmt::print("agglo-impact: removed {} temporary file{} of an interrupted run in {}\n", stale,
                 stale == 1 ? "" : "s", out);
    write_json(out + "/run.json", run_json(*test, threads));

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const Simulation& sim = test->simulation();
    const auto every_checkpoint = static_cast<std::uint64_t>(config.run.checkpoint_every);
    const auto every_row = static_cast<std::uint64_t>(config.impact.output_every);
    const auto vtk_every = static_cast<std::uint64_t>(config.impact.vtk_every);
    app::Progress progress("agglo-impact", 1.0, common.quiet);
    auto clock = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
      const auto now = std::chrono::steady_clock::now();
      const double s = std::chrono::duration<double>(now - clock).count();
      clock = now;
      return s;
    };
    const auto checkpoint = [&] {
      test->add_wall_seconds(elapsed());
      write_series(out, *test);
      io::write_checkpoint(checkpoint_path(out), kKind, test->save());
    };
    io::FrameWriterOptions options;
    options.resume = !resume_dir.empty();
    options.resume_time = sim.time();
    options.walls = "target";
    io::FrameWriter frames(out + "/vtk", options);
    const auto write_frame = [&] {
      const Fragments f = test->fragments();
      io::FrameInfo info;
      info.fragment = &f.of;
      frames.write(sim, info);
    };
    const auto launched = [&] { return test->phase() != ImpactTest::Phase::relax; };
    const auto impact_steps = [&] { return sim.steps_done() - test->series().front().step; };
    const auto chunk = [&]() -> std::uint64_t {
      std::uint64_t n = std::min<std::uint64_t>(every_row, 200);
      if (vtk_every > 0 && launched()) n = std::min(n, vtk_every - impact_steps() % vtk_every);
      return n;
    };
    std::uint64_t last_steps = sim.steps_done();
    auto rate_clock = std::chrono::steady_clock::now();
    auto series_clock = std::chrono::steady_clock::now();
    std::size_t rows_written = test->series().size();
    for (;;) {
      const bool was_launched = launched();
      bool done = false;
      try {
        done = test->advance(chunk());
      } catch (const DivergenceError&) {
        io::write_xyzr(out + "/diverged.xyzr", sim.particles());
        throw;
      }
      const std::uint64_t steps = sim.steps_done();
      // The first frame is the state at launch, the last the end state.
      if (!was_launched && launched())
        write_frame();
      else if (launched() && (done || (vtk_every > 0 && impact_steps() % vtk_every == 0)))
        write_frame();
      if (done) break;
      if (every_checkpoint > 0 && steps / every_checkpoint != last_steps / every_checkpoint)
        checkpoint();
      if (test->series().size() != rows_written &&
          std::chrono::steady_clock::now() - series_clock >= std::chrono::seconds(1)) {
        write_series(out, *test);
        rows_written = test->series().size();
        series_clock = std::chrono::steady_clock::now();
      }
      if (g_signal != 0) {
        checkpoint();
        const int code = g_signal == SIGINT ? 130 : 143;
        if (!common.quiet)
          fmt::print(stderr, "\nagglo-impact: interrupted at step {}; resume with --resume {}\n",
                     steps, out);
        return code;
      }
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - rate_clock).count();
      const double rate = dt > 0 ? static_cast<double>(steps - last_steps) / dt : 0.0;
      rate_clock = now;
      last_steps = steps;
      if (!launched()) {
        progress.update(0.0, fmt::format("relaxing, step {} ({:.0f} steps/s)", steps, rate));
      } else {
        const ImpactRow& row = test->series().back();
        progress.update(test->progress(),
                        fmt::format("t {:.3g} s, {} fragments, largest {:.3f}, {} broken "
                                    "({:.0f} steps/s)",
                                    row.time, row.fragments, row.largest_fragment_mass_fraction,
                                    row.bonds_broken_total, rate));
      }
    }
    checkpoint();
    io::write_xyzr(out + "/final.xyzr", sim.particles());
    nlohmann::json summary = test->summary_json();
    summary["threads"] = threads;
    write_json(out + "/summary.json", summary);
    io::write_file_atomically(out + "/fragments.csv",
                              [&](std::ostream& s) { s << test->fragments_csv(); });
    write_json(out + "/run.json", run_json(*test, threads));
    progress.finish(
        fmt::format("{} ({}): damage {:.3f}, {} fragments, largest {:.3f}, energy balance {:.2g}",
                    summary["regime"].get<std::string>(), summary["end"].get<std::string>(),
                    summary["damage_ratio"].get<double>(), summary["fragments"].get<std::size_t>(),
                    summary["largest_fragment_mass_fraction"].get<double>(),
                    summary["energy_balance_error"].get<double>()));
    if (!common.quiet)
      fmt::print(
          "results in {}/ (summary.json, series.csv, fragments.csv, run.json, final.xyzr); "
          "ParaView: open {}/vtk/particles.pvd and colour by fragment\n",
          out, out);
    return 0;
  });
}
