#pragma once
// Pictures drawn by gnuplot (Debian package gnuplot-nox): agglo-study's figures and
// agglo-compress's stress-strain curve. Each picture is a script (NAME.gp) written beside its
// data, so it can be restyled and redrawn by hand; gnuplot draws it into NAME.png.partial, renamed
// to NAME.png once whole.
#include <filesystem>
#include <string>

namespace agglo::app {

// `name` as given if it holds a '/', else the first executable of that name on PATH; "" if none.
std::string find_program(const std::string& name);

// The first lines of every script: PNG through cairo where gnuplot has it (smoother lines and
// UTF-8 labels), else gnuplot's own png terminal; `-e "outfile='...'"` names the output.
// `app` and `what` make its comment ("agglo-study: Fig. 3 ...").
std::string gnuplot_preamble(const std::string& app, const std::string& name,
                             const std::string& what, const std::string& data, int width,
                             int height);

// Runs `program -e "outfile='<name>.png.partial'" <name>.gp` in `dir`, its messages appended to
// `log`, and renames the picture to <name>.png when gnuplot succeeds. Returns gnuplot's exit code
// (-1 if it could not start).
int run_gnuplot(const std::string& program, const std::filesystem::path& dir,
                const std::string& name, const std::filesystem::path& log);

}  // namespace agglo::app
