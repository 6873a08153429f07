#pragma once
// What every Agglo app shares (docs/apps.md, "Every app"): the common options, turning them into a
// Config, and turning errors into messages and exit codes (0 done, 2 bad input, 1 failure while
// running).
//
// An app's main() is then a short recipe:
//
//   int main(int argc, char** argv) {
//     CLI::App app{"agglo-pack: packs spheres in a box"};
//     agglo::app::CommonOptions common;
//     common.out_dir = "out/pack";          // the default --out, shown by --help
//     agglo::app::add_common_options(app, common);
//     return agglo::app::run_app("pack", argc, argv, app, [&] {
//       const agglo::Config config = agglo::app::resolve_config(common);
//       ...
//       return 0;
//     });
//   }
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "agglo/setup/config.hpp"

namespace agglo::app {

struct CommonOptions {
  std::vector<std::string> config_files;  // --config FILE, repeatable, later wins
  std::vector<std::string> overrides;     // --set section.key=value, repeatable, wins over files
  std::string out_dir;                    // --out DIR; set the app's default before registering
  std::optional<int> threads;             // --threads N, over run.threads
  std::optional<std::uint64_t> seed;      // --seed N, over run.seed
  bool quiet = false;                     // --quiet: no progress output
};

// Registers --config, --set, --out, --threads, --seed and --quiet on `app`, each with its default
// in the --help text. `options` is filled while `app` parses, so it must outlive the parse. An app
// that needs --out can make it required with `app.get_option("--out")->required()`.
void add_common_options(CLI::App& app, CommonOptions& options);

// load_config(config_files, overrides), then --threads and --seed over run.threads and run.seed.
// Throws InputError as load_config does.
Config resolve_config(const CommonOptions& options);

// Parses the command line, then runs body() and returns its exit code. A CLI11 parse error prints
// CLI11's own message and gives 2 (--help prints the help and gives 0); an InputError from body
// prints "agglo-<name>: error: <message>" on stderr and gives 2; a RunError or any other exception
// prints the same way and gives 1. Never lets an exception escape.
int run_app(const std::string& name, int argc, const char* const* argv, CLI::App& app,
            const std::function<int()>& body);

}  // namespace agglo::app
