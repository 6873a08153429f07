#pragma once
// Which files make up the frame agglo-render draws, and the frame's time and strain, from what the
// user named: a frame folder (its collections, else its newest particles_*.vtp), a collection
// (.pvd), or one .vtp file (its siblings of the same frame number join it).
#include <optional>
#include <string>

#include <vtkSmartPointer.h>

class vtkPolyData;

namespace agglo::render {

struct Frame {
  vtkSmartPointer<vtkPolyData> particles;  // null when the frame has none
  vtkSmartPointer<vtkPolyData> contacts;
  vtkSmartPointer<vtkPolyData> platens;
  vtkSmartPointer<vtkPolyData> target;  // an impact's wall
  std::string label;                    // the frame's file or name, for messages
  std::optional<double> time;           // (s)
  std::optional<double> strain;         // stored by the writer, or derived from the platens
};

// `frame`: which entry of a collection (default the last). Throws InputError naming the file for
// anything missing or unreadable.
Frame load_frame(const std::string& input, std::optional<std::size_t> frame);

// Reads one .vtp through vtkXMLPolyDataReader; VTK's own complaint becomes the InputError.
vtkSmartPointer<vtkPolyData> read_polydata(const std::string& path);

}  // namespace agglo::render
