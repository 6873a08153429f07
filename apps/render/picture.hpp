#pragma once
// The picture agglo-render draws from one frame: particles as translucent spheres of their radius,
// contacts as tubes whose radius grows with |normal force|, compressive red and tensile blue on a
// colour bar, the platens (or an impact's target wall) as faint squares, and the time and strain
// in a corner.
#include <string>

#include "frame_files.hpp"

namespace agglo::render {

struct PictureOptions {
  int width = 1200, height = 900;  // (pixels)
  double sphere_opacity = 0.25;
  bool platens = true;
  // Colour each particle by its fragment (the point array "fragment" of an impact's frames),
  // each fragment its own colour, instead of one grey.
  bool colour_by_fragment = false;
};

// Renders off-screen (a display is still needed: see main.cpp) and writes the PNG under a
// temporary name, renamed once whole. Throws InputError when the frame lacks the arrays it needs,
// RunError when the picture cannot be made or written.
void write_picture(const Frame& frame, const PictureOptions& options, const std::string& png);

}  // namespace agglo::render
