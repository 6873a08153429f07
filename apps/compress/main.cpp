// agglo-compress: the diametrical compression of one wet granule (docs/model.md#compression and
// #measures).
//   agglo-compress --granule granule.xyzr --config ... --out DIR
//   agglo-compress --resume DIR            (continues from DIR/checkpoint/, bitwise)
// Writes run.json, series.csv, summary.json, final.xyzr, checkpoint/ and (compress.vtk_every > 0)
// vtk/ into DIR. SIGINT/SIGTERM
// write a checkpoint and exit with 130/143.
#include <omp.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/version.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/checkpoint.hpp"
#include "agglo/io/vtk_writer.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/setup/convergence_checks.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "agglo/setup/speed_notes.hpp"
#include "cli.hpp"
#include "folder_lock.hpp"
#include "gnuplot.hpp"
#include "progress.hpp"
#include "run_files.hpp"

using namespace agglo;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) {
  g_signal = s;
}

constexpr const char* kKind = "agglo-compress";

using app::checkpoint_path;
using app::write_json;

void write_series(const std::string& dir, const CompressionTest& test) {
  io::write_file_atomically(dir + "/series.csv", [&](std::ostream& s) {
    s << series_header() << "\n";
    for (const SeriesRow& r : test.series())
      s << series_line(r) << "\n";
  });
}

nlohmann::json run_json(const CompressionTest& test, int threads) {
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

// stress_strain.gp beside series.csv, and its picture: sigma_zz/sigma_c against the strain with
// the peak marked. Returns the picture's path, or why there is none.
struct Picture {
  std::string path, problem;
};
Picture draw_stress_strain(const std::string& out, const RunSummary& summary,
                           const std::string& gnuplot) {
  const double peak = summary.peak_stress_ratio;
  const double strain = summary.peak_strain;
  const bool found = summary.peak_found;
  const std::string script =
      app::gnuplot_preamble("agglo-compress", "stress_strain",
                            "the platen stress over sigma_c against the strain, the peak marked",
                            "series.csv", 800, 560) +
      "set datafile separator \",\"\n"
      "set xlabel \"strain ε\"\n"
      "set ylabel \"σ_{zz} / σ_c\"\n"
      "set key bottom right\n" +
      fmt::format("set title \"{}\"\n",
                  found ? fmt::format("peak σ_p/σ_c = {:.4g} at ε = {:.4g}", peak, strain)
                        : std::string("no peak: the stress still rises at the end")) +
      fmt::format("set label 1 \"\" at {}, {} point pt 7 ps 2 lc rgb \"black\"\n", strain, peak) +
      "plot \"series.csv\" using \"strain\":\"stress_ratio\" with lines lw 2 title "
      "\"platen stress\", \\\n"
      "     \"series.csv\" using \"strain\":(column(\"stress_internal\") / "
      "column(\"stress_wall\") * column(\"stress_ratio\")) with lines lw 1 dt 2 title "
      "\"Love-Weber stress\"\n";
  io::write_file_atomically(out + "/stress_strain.gp", [&](std::ostream& s) { s << script; });
  if (gnuplot == "none") return {"", "--gnuplot none"};
  const std::string program = app::find_program(gnuplot);
  if (program.empty())
    return {"", fmt::format("gnuplot not found ('{}'); install gnuplot-nox, then run `gnuplot "
                            "stress_strain.gp` in {}",
                            gnuplot, out)};
  const std::string log = out + "/gnuplot.log";
  std::filesystem::remove(log);
  const int code = app::run_gnuplot(program, out, "stress_strain", log);
  if (code != 0)
    return {"", fmt::format("gnuplot failed (exit {}); its messages are in {}", code, log)};
  std::filesystem::remove(log);
  return {out + "/stress_strain.png", ""};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-compress: crushes a wet granule between two platens (docs/model.md#compression)"};
  app::CommonOptions common;
  common.out_dir = "out/compress";
  std::string granule_file, resume_dir;
  cli.add_option("--granule", granule_file, "granule particle set (.xyzr) to compress");
  cli.add_option("--resume", resume_dir, "continue the run in DIR from its last checkpoint");
  std::string gnuplot = "gnuplot";
  cli.add_option("--gnuplot", gnuplot,
                 "gnuplot program that draws stress_strain.png at the end (a name looked up on "
                 "PATH, or a path); \"none\" writes its script only (default: gnuplot)")
      ->type_name("PROGRAM");
  app::add_common_options(cli, common);
  return app::run_app("compress", argc, argv, cli, [&]() -> int {
    std::unique_ptr<CompressionTest> test;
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
      test = CompressionTest::load(io::read_checkpoint(path, kKind), "checkpoint " + path);
    } else {
      const Config config = app::resolve_config(common);
      if (granule_file.empty()) throw InputError("--granule FILE is required (or --resume DIR)");
      ParticleStore granule = io::read_xyzr(granule_file, config.particles.density);
      check_memory(memory_estimate(granule.size(), true),
                   fmt::format("{} ({} particles)", granule_file, granule.size()));
      test = std::make_unique<CompressionTest>(config, std::move(granule));
      lock.emplace(out, common.quiet);
    }
    const Config& config = test->config();
    if (!common.quiet)
      for (const std::string& w :
           convergence_warnings(config, test->stability(), test->simulation().particles().size()))
        fmt::print(stderr, "agglo-compress: warning: {}\n", w);
    if (!common.quiet)
      for (const std::string& n :
           slow_setting_notes(config, true, config.compress.mass_scaling == MassScaling::damping))
        fmt::print(stderr, "agglo-compress: note: {}\n", n);
    int threads = config.run.threads;
    if (common.threads) threads = *common.threads;
    if (threads > 0) omp_set_num_threads(threads);
    threads = omp_get_max_threads();
    std::filesystem::create_directories(out + "/checkpoint");
    // A run killed while writing left its temporary file; the file it was writing is whole.
    if (const std::size_t stale = io::remove_abandoned_temporaries(out); stale > 0 && !common.quiet)
      fmt::print("agglo-compress: removed {} temporary file{} of an interrupted run in {}\n", stale,
                 stale == 1 ? "" : "s", out);
    write_json(out + "/run.json", run_json(*test, threads));

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const Simulation& sim = test->simulation();
    const auto every_row = static_cast<std::uint64_t>(config.compress.output_every);
    const auto every_checkpoint = static_cast<std::uint64_t>(config.run.checkpoint_every);
    app::Progress progress("agglo-compress", config.compress.strain_max, common.quiet);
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
    std::size_t rows_written = test->series().size();
    auto series_clock = std::chrono::steady_clock::now();
    std::uint64_t last_steps = sim.steps_done();
    auto rate_clock = std::chrono::steady_clock::now();
    // VTK frames every compress.vtk_every loading steps, at the start of loading and at the end.
    const auto vtk_every = static_cast<std::uint64_t>(config.compress.vtk_every);
    std::unique_ptr<io::FrameWriter> frames;
    if (vtk_every > 0) {
      io::FrameWriterOptions options;
      options.resume = !resume_dir.empty();
      options.resume_time = sim.time();
      frames = std::make_unique<io::FrameWriter>(out + "/vtk", options);
    }
    const auto loading = [&] { return test->phase() != CompressionTest::Phase::relax; };
    const auto chunk = [&]() -> std::uint64_t {
      std::uint64_t n = std::min<std::uint64_t>(every_row, 200);
      if (frames && loading()) n = std::min(n, vtk_every - test->loading_steps_done() % vtk_every);
      return n;
    };
    const auto advance = [&] {
      try {
        return test->advance(chunk());
      } catch (const DivergenceError&) {
        // A diagnostic frame of the diverged state beside the results; the last good checkpoint
        // stays as it is.
        io::write_xyzr(out + "/diverged.xyzr", sim.particles());
        if (frames) frames->write(sim, {test->strain()});
        throw;
      }
    };
    for (;;) {
      const bool done = advance();
      const std::uint64_t steps = sim.steps_done();
      if (frames && loading() && (test->loading_steps_done() % vtk_every == 0 || done))
        frames->write(sim, {test->strain()});
      if (done) break;
      if (every_checkpoint > 0 && steps / every_checkpoint != last_steps / every_checkpoint)
        checkpoint();
      // series.csv is rewritten whole (atomically), so not on every row: with a row every few
      // steps that alone made a run quadratic in its rows. Every second at most, and at every
      // checkpoint and at the end.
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
          fmt::print(stderr, "\nagglo-compress: interrupted at step {}; resume with --resume {}\n",
                     steps, out);
        return code;
      }
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - rate_clock).count();
      const double rate = dt > 0 ? static_cast<double>(steps - last_steps) / dt : 0.0;
      rate_clock = now;
      last_steps = steps;
      const SeriesRow& row = test->series().empty() ? SeriesRow{} : test->series().back();
      progress.update(test->strain(),
                      test->phase() == CompressionTest::Phase::relax
                          ? fmt::format("relaxing, step {} ({:.0f} steps/s)", steps, rate)
                          : fmt::format("strain {:.4f} stress/sigma_c {:.3f} ({:.0f} steps/s)",
                                        test->strain(), row.stress_ratio, rate));
    }
    checkpoint();
    io::write_xyzr(out + "/final.xyzr", sim.particles());
    RunSummary summary = test->summary();
    summary.threads = threads;
    write_json(out + "/summary.json", summary.to_json());
    write_json(out + "/run.json", run_json(*test, threads));
    progress.finish(fmt::format("peak sigma/sigma_c {:.4g} at strain {:.4g}{}",
                                summary.peak_stress_ratio, summary.peak_strain,
                                summary.peak_found ? "" : " (no peak: still rising)"));
    // A picture is a convenience: a missing gnuplot is said, never a failed run.
    const Picture picture = draw_stress_strain(out, summary, gnuplot);
    if (!common.quiet) {
      fmt::print("results in {}/ (summary.json, series.csv, run.json, final.xyzr){}\n", out,
                 frames ? fmt::format("; ParaView: open {}/vtk/particles.pvd and contacts.pvd", out)
                        : std::string());
      if (!picture.path.empty())
        fmt::print("stress-strain curve: {}\n", picture.path);
      else if (gnuplot != "none")
        fmt::print(stderr, "agglo-compress: no stress_strain.png: {}\n", picture.problem);
    }
    return 0;
  });
}
