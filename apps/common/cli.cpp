#include "cli.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <limits>

#include "agglo/base/errors.hpp"
#include "agglo/base/version.hpp"

namespace agglo::app {

constexpr std::uint64_t kSeedMax = std::numeric_limits<std::int64_t>::max();  // TOML integers

void add_common_options(CLI::App& app, CommonOptions& options) {
  const RunConfig defaults;
  app.add_option("--config", options.config_files,
                 "TOML configuration file; repeat to layer files, later ones win "
                 "(default: none, the built-in defaults; every key, its default and range: "
                 "docs/config.md, or agglo-run --config-reference)")
      ->type_name("FILE")
      ->allow_extra_args(false);
  app.add_option("--set", options.overrides,
                 "override one key, e.g. --set contact.friction=0.5; repeatable, wins over the "
                 "files (default: none)")
      ->type_name("SECTION.KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--out", options.out_dir,
                 fmt::format("output folder (default: {})",
                             options.out_dir.empty() ? "none" : options.out_dir))
      ->type_name("DIR");
  app.add_option_function<int>(
         "--threads", [&options](const int& n) { options.threads = n; },
         fmt::format("OpenMP threads, 0 = all cores; wins over run.threads (default: run.threads "
                     "of the configuration, built-in {})",
                     defaults.threads))
      ->type_name("N")
      ->check(CLI::Range(0, std::numeric_limits<int>::max()).description(""))
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option_function<std::uint64_t>(
         "--seed", [&options](const std::uint64_t& n) { options.seed = n; },
         fmt::format("random seed; wins over run.seed (default: run.seed of the configuration, "
                     "built-in {})",
                     defaults.seed))
      ->type_name("N")
      ->check(CLI::Range(std::uint64_t{0}, kSeedMax).description(""))
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_flag("--quiet", options.quiet, "no progress output, only errors (default: off)");
}

Config resolve_config(const CommonOptions& options) {
  Config config = load_config(options.config_files, options.overrides);
  if (options.threads) {
    if (*options.threads < 0)
      throw InputError(fmt::format("--threads {}: must be >= 0", *options.threads));
    config.run.threads = *options.threads;
  }
  if (options.seed) {
    if (*options.seed > kSeedMax)
      throw InputError(fmt::format("--seed {}: must be <= {}", *options.seed, kSeedMax));
    config.run.seed = *options.seed;
  }
  return config;
}

namespace {

int report(const std::string& name, const char* message, int code) {
  std::fflush(stdout);  // keep what the app printed before the error in order
  fmt::print(stderr, "agglo-{}: error: {}\n", name, message);
  return code;
}

}  // namespace

int run_app(const std::string& name, int argc, const char* const* argv, CLI::App& app,
            const std::function<int()>& body) {
  try {
    app.set_version_flag("--version", "agglo-" + name + " " + version_text(),
                         "print the version and the commit it was built from, and exit");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : 2;  // --help and --version are "errors" with code 0
    }
    return body();
  } catch (const InputError& e) {
    return report(name, e.what(), 2);
  } catch (const RunError& e) {
    return report(name, e.what(), 1);
  } catch (const std::exception& e) {
    return report(name, e.what(), 1);
  } catch (...) {
    return report(name, "unknown failure", 1);
  }
}

}  // namespace agglo::app
