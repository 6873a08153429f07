#pragma once
// The paper's Fig. 3, 4 and 5 drawn by gnuplot (Debian package gnuplot-nox). For each figure the
// study writes, beside the PNG, the data it plots (figN_*.dat, plain columns with a header) and
// the gnuplot script (figN_*.gp), so a picture can be restyled or redrawn by hand with
// `gnuplot figN_*.gp` in the study folder.
//
// gnuplot missing: the data and scripts are still written, the PNGs are not, and the result says
// so; agglo-study then ends with exit 1 after writing its tables and report (a study asked for
// pictures that it did not make has not done all it was asked), unless figures were turned off
// with `--gnuplot none`.
#include <filesystem>
#include <string>
#include <vector>

#include "tables.hpp"

namespace agglo::study {

struct Figure {
  std::string name;     // "fig3_stress_strain"
  std::string caption;  // for report.md
  bool has_data = false;
  bool drawn = false;  // the PNG was made now
};

struct FigureResult {
  std::vector<Figure> figures;
  std::string problem;  // why some PNG is missing (empty if none is)
  bool turned_off = false;
};

// Writes every figure's .dat and .gp into `out`, then runs `gnuplot` (a program name looked up
// on PATH, a path, or "none") on each script in `out`. Never throws for a gnuplot problem: it is
// reported in FigureResult::problem.
FigureResult make_figures(const std::filesystem::path& out, const Grid& grid,
                          const std::vector<GridPoint>& points, const std::vector<RunRecord>& runs,
                          const std::string& gnuplot);

// Runs `gnuplot` (a name looked up on PATH, or a path) on the script of each figure with data in
// `out`, marking those drawn; returns why some PNG is missing ("" if none is).
std::string draw_figures(const std::filesystem::path& out, std::vector<Figure>& figures,
                         const std::string& gnuplot);

}  // namespace agglo::study
