// agglo-render: a picture of one VTK frame, made headless with VTK's own rendering: the particles
// as translucent spheres, the force chains as tubes (red compressive, blue tensile, thicker for
// larger |normal force|), a colour bar, and the time and strain in a corner. Given a frame folder
// it draws the last frame its collections list.
//
//   agglo-render out/demo/compress/vtk --out demo.png
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "cli.hpp"
#include "frame_files.hpp"
#include "picture.hpp"

using namespace agglo;

namespace {

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string candidate = dirs.substr(start, end - start) + "/" + program;
    if (end > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return {};
}

// Debian's VTK draws through GLX only, so even off-screen rendering needs an X server. Without
// one, run again under xvfb-run (a private virtual server for this one picture) rather than make
// every user remember to.
void ensure_display(int argc, char** argv) {
  const char* display = std::getenv("DISPLAY");
  if (display && *display) return;
  if (std::getenv("AGGLO_RENDER_UNDER_XVFB"))
    throw RunError("xvfb-run started, but DISPLAY is still unset");
  const std::string xvfb = find_on_path("xvfb-run");
  if (xvfb.empty())
    throw RunError(
        "no X display (DISPLAY is unset) and no xvfb-run to make one: install xvfb and xauth "
        "(scripts/setup), or run under an X server");
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw RunError(fmt::format("cannot find this program to restart it: {}", ec.message()));
  ::setenv("AGGLO_RENDER_UNDER_XVFB", "1", 1);
  std::vector<std::string> words = {"xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", self};
  for (int k = 1; k < argc; ++k)
    words.emplace_back(argv[k]);
  std::vector<char*> args;
  for (std::string& w : words)
    args.push_back(w.data());
  args.push_back(nullptr);
  std::fflush(nullptr);
  ::execv(xvfb.c_str(), args.data());
  throw RunError(fmt::format("cannot run {}: {}", xvfb, std::strerror(errno)));
}

void parse_size(const std::string& text, render::PictureOptions& o) {
  static const std::regex pattern("^([0-9]{1,5})x([0-9]{1,5})$");
  std::smatch m;
  if (!std::regex_match(text, m, pattern))
    throw InputError(
        fmt::format("--size {}: expected WIDTHxHEIGHT in pixels, e.g. 1200x900", text));
  o.width = std::stoi(m[1].str());
  o.height = std::stoi(m[2].str());
  if (o.width < 64 || o.height < 64 || o.width > 8192 || o.height > 8192)
    throw InputError(fmt::format("--size {}: each side must be in 64..8192 pixels", text));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"agglo-render: a PNG picture of a VTK frame (particles and force chains)"};
  std::string input, png, size = "1200x900";
  std::optional<std::size_t> frame;
  render::PictureOptions options;
  bool no_platens = false, quiet = false;
  cli.add_option(
         "input", input,
         "a frame folder (e.g. out/demo/compress/vtk: its last frame), a .pvd collection or a "
         "frame .vtp file")
      ->required()
      ->type_name("FRAME_DIR|FILE");
  cli.add_option("--out", png, "the PNG to write (required)")->required()->type_name("PNG");
  cli.add_option("--size", size, "picture size in pixels (default: 1200x900)")
      ->type_name("WIDTHxHEIGHT");
  cli.add_option_function<std::size_t>(
         "--frame", [&](const std::size_t& k) { frame = k; },
         "which frame of the collection, from 0 (default: the last)")
      ->type_name("N");
  cli.add_option("--opacity", options.sphere_opacity,
                 "opacity of the particle spheres, 0..1 (default: 0.25)")
      ->check(CLI::Range(0.0, 1.0).description(""));
  cli.add_flag("--no-platens", no_platens,
               "leave the platens, or an impact's target wall, out (default: drawn)");
  std::string colour = "grey";
  cli.add_option("--colour", colour,
                 "the particles' colour: \"grey\", or \"fragment\" (each fragment of an impact "
                 "its own colour; opaque unless --opacity says otherwise) (default: grey)")
      ->check(CLI::IsMember({"grey", "fragment"}))
      ->type_name("grey|fragment");
  cli.add_flag("--quiet", quiet, "print nothing but errors (default: off)");
  return app::run_app("render", argc, argv, cli, [&] {
    parse_size(size, options);
    options.platens = !no_platens;
    options.colour_by_fragment = colour == "fragment";
    if (options.colour_by_fragment && cli.count("--opacity") == 0) options.sphere_opacity = 1.0;
    // Read first: a bad input is reported before any X server is started for it.
    const render::Frame f = render::load_frame(input, frame);
    ensure_display(argc, argv);
    render::write_picture(f, options, png);
    if (!quiet) fmt::print("agglo-render: wrote {} ({}x{})\n", png, options.width, options.height);
    return 0;
  });
}
