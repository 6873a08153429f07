#include "picture.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkCornerAnnotation.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkGlyph3DMapper.h>
#include <vtkIdList.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkWindowToImageFilter.h>

#include "agglo/base/errors.hpp"

namespace agglo::render {

namespace {

// Compressive (f_n > 0) light to dark red, tensile (f_n < 0) light to dark blue, with a jump at
// zero: the two kinds stay apart however weak a force is.
vtkNew<vtkColorTransferFunction> force_colours(double max_force) {
  vtkNew<vtkColorTransferFunction> c;
  const double m = max_force > 0 ? max_force : 1.0, zero = 1e-9 * m;
  c->AddRGBPoint(-m, 0.03, 0.19, 0.58);
  c->AddRGBPoint(-zero, 0.55, 0.75, 1.00);
  c->AddRGBPoint(zero, 1.00, 0.66, 0.50);
  c->AddRGBPoint(m, 0.70, 0.02, 0.02);
  return c;
}

double mean_radius(const Frame& f) {
  if (f.particles) {
    vtkDataArray* r = f.particles->GetPointData()->GetArray("radius");
    if (!r) throw InputError(fmt::format("{}: the particles have no 'radius' array", f.label));
    double sum = 0;
    for (vtkIdType i = 0; i < r->GetNumberOfTuples(); ++i)
      sum += r->GetComponent(i, 0);
    if (r->GetNumberOfTuples() > 0) return sum / static_cast<double>(r->GetNumberOfTuples());
  }
  // Contacts alone: half the mean branch length stands in for the radius.
  double sum = 0;
  const vtkIdType cells = f.contacts ? f.contacts->GetNumberOfCells() : 0;
  for (vtkIdType c = 0; c < cells; ++c) {
    double b[6];
    f.contacts->GetCellBounds(c, b);
    sum += 0.5 * std::hypot(b[1] - b[0], b[3] - b[2], b[5] - b[4]);
  }
  return cells > 0 ? sum / static_cast<double>(cells) : 1.0;
}

struct ContactTubes {
  vtkSmartPointer<vtkPolyData> lines;  // two points a contact, carrying tube_radius, normal_force
  double max_force = 0;
  std::size_t compressive = 0, tensile = 0;
};

// Each contact as its own two-point line, so the tube filter can give it a radius of its own:
// from 0.06 of the mean particle radius at zero force to 0.4 at the largest |f_n|.
ContactTubes contact_lines(const Frame& f, double radius) {
  ContactTubes t;
  t.lines = vtkSmartPointer<vtkPolyData>::New();
  if (!f.contacts) return t;
  vtkDataArray* force = f.contacts->GetCellData()->GetArray("normal_force");
  if (!force) throw InputError(fmt::format("{}: the contacts have no 'normal_force'", f.label));
  const vtkIdType cells = f.contacts->GetNumberOfCells();
  for (vtkIdType c = 0; c < cells; ++c)
    t.max_force = std::max(t.max_force, std::abs(force->GetComponent(c, 0)));
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkDoubleArray> tube_radius, normal_force;
  tube_radius->SetName("tube_radius");
  normal_force->SetName("normal_force");
  vtkNew<vtkIdList> ends;
  for (vtkIdType c = 0; c < cells; ++c) {
    f.contacts->GetCellPoints(c, ends);
    if (ends->GetNumberOfIds() != 2) continue;
    const double fn = force->GetComponent(c, 0);
    (fn >= 0 ? t.compressive : t.tensile) += 1;
    const double share = t.max_force > 0 ? std::abs(fn) / t.max_force : 0.0;
    const double r = radius * (0.06 + 0.34 * share);
    vtkIdType ids[2];
    for (int e = 0; e < 2; ++e) {
      ids[e] = points->InsertNextPoint(f.contacts->GetPoint(ends->GetId(e)));
      tube_radius->InsertNextValue(r);
      normal_force->InsertNextValue(fn);
    }
    lines->InsertNextCell(2, ids);
  }
  t.lines->SetPoints(points);
  t.lines->SetLines(lines);
  t.lines->GetPointData()->AddArray(normal_force);
  t.lines->GetPointData()->AddArray(tube_radius);
  t.lines->GetPointData()->SetActiveScalars("tube_radius");
  return t;
}

// A distinct colour for each fragment id: hues spread by the golden ratio, so neighbouring ids
// differ, the largest fragment (usually the smallest id) a steady blue.
vtkNew<vtkLookupTable> fragment_colours(vtkDataArray* fragment) {
  double range[2];
  fragment->GetRange(range);
  const int count = std::max(1, static_cast<int>(range[1]) + 1);
  vtkNew<vtkLookupTable> table;
  table->SetNumberOfTableValues(count);
  table->SetTableRange(0.0, static_cast<double>(count - 1));
  for (int k = 0; k < count; ++k) {
    const double hue = std::fmod(0.6 + 0.618033988749895 * k, 1.0);
    // HSV to RGB at saturation 0.75 and value 0.9.
    const double h6 = hue * 6.0, c = 0.9 * 0.75, x = c * (1.0 - std::abs(std::fmod(h6, 2.0) - 1.0));
    const double m = 0.9 - c;
    double rgb[3] = {0, 0, 0};
    const int sector = static_cast<int>(h6) % 6;
    const double pick[6][3] = {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}};
    for (int a = 0; a < 3; ++a)
      rgb[a] = pick[sector][a] + m;
    table->SetTableValue(k, rgb[0], rgb[1], rgb[2], 1.0);
  }
  table->Build();
  return table;
}

void add_particles(vtkRenderer* renderer, const Frame& f, double opacity, bool by_fragment) {
  if (!f.particles || f.particles->GetNumberOfPoints() == 0) return;
  vtkNew<vtkSphereSource> sphere;  // radius 0.5: scaled by 2 R, a sphere of radius R
  const bool many = f.particles->GetNumberOfPoints() > 5000;
  sphere->SetThetaResolution(many ? 12 : 20);
  sphere->SetPhiResolution(many ? 8 : 14);
  vtkNew<vtkGlyph3DMapper> glyphs;
  glyphs->SetInputData(f.particles);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->SetScaleArray("radius");
  glyphs->SetScaleModeToScaleByMagnitude();
  glyphs->SetScaleFactor(2.0);
  glyphs->ScalarVisibilityOff();
  if (by_fragment) {
    vtkDataArray* fragment = f.particles->GetPointData()->GetArray("fragment");
    if (!fragment)
      throw InputError(fmt::format(
          "{}: --colour fragment needs the particles' 'fragment' array (agglo-impact's frames "
          "carry it)",
          f.label));
    glyphs->ScalarVisibilityOn();
    glyphs->SetScalarModeToUsePointFieldData();
    glyphs->SelectColorArray("fragment");
    glyphs->SetColorModeToMapScalars();
    auto table = fragment_colours(fragment);
    glyphs->SetLookupTable(table);
    glyphs->UseLookupTableScalarRangeOn();
  }
  vtkNew<vtkActor> actor;
  actor->SetMapper(glyphs);
  actor->GetProperty()->SetColor(0.72, 0.74, 0.78);
  actor->GetProperty()->SetOpacity(opacity);
  renderer->AddActor(actor);
}

void add_contacts(vtkRenderer* renderer, const ContactTubes& t, vtkColorTransferFunction* colours) {
  if (t.lines->GetNumberOfCells() == 0) return;
  vtkNew<vtkTubeFilter> tubes;
  tubes->SetInputData(t.lines);
  tubes->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
  tubes->SetNumberOfSides(10);
  tubes->CappingOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(tubes->GetOutputPort());
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray("normal_force");
  mapper->SetLookupTable(colours);
  mapper->UseLookupTableScalarRangeOn();
  mapper->ScalarVisibilityOn();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetSpecular(0.3);
  renderer->AddActor(actor);
}

// The compression's platens or the impact's target wall: faint squares with their edges.
void add_walls(vtkRenderer* renderer, vtkPolyData* walls) {
  if (!walls || walls->GetNumberOfCells() == 0) return;
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(walls);
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.55, 0.58, 0.62);
  actor->GetProperty()->SetOpacity(0.12);
  actor->GetProperty()->EdgeVisibilityOn();
  actor->GetProperty()->SetEdgeColor(0.35, 0.37, 0.40);
  renderer->AddActor(actor);
}

void add_colour_bar(vtkRenderer* strip, vtkColorTransferFunction* colours) {
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(colours);
  bar->SetTitle("f_n (N)");
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%-#8.2g");
  bar->SetMaximumNumberOfColors(256);
  bar->SetPosition(0.04, 0.08);
  bar->SetPosition2(0.92, 0.84);
  bar->SetBarRatio(0.3);
  // A font that fits the strip: a label such as "-5.1e-05" is about 5 font sizes wide, beside a
  // bar of 0.3 of the strip, which is 0.18 of the picture's width.
  const int* size = strip->GetRenderWindow()->GetSize();
  const int font = std::max(6, std::min(size[0] * 18 / 1000, size[1] / 40));
  bar->UnconstrainedFontSizeOn();
  bar->SetVerticalTitleSeparation(font);  // keeps the title clear of the top label
  for (vtkTextProperty* p : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    p->SetFontSize(font);
    p->SetColor(0.1, 0.1, 0.1);
    p->ShadowOff();
    p->ItalicOff();
  }
  bar->GetTitleTextProperty()->BoldOn();
  strip->AddActor2D(bar);
}

void add_corner_text(vtkRenderer* renderer, const Frame& f, const ContactTubes& t) {
  const vtkIdType particles = f.particles ? f.particles->GetNumberOfPoints() : 0;
  std::string top = f.time ? fmt::format("t = {:.4g} s", *f.time) : std::string("t unknown");
  if (f.strain) top += fmt::format("    strain {:.4f}", *f.strain);
  top += fmt::format("\n{} particles, {} contacts", particles, t.compressive + t.tensile);
  vtkNew<vtkCornerAnnotation> corner;
  corner->SetText(vtkCornerAnnotation::UpperLeft, top.c_str());
  corner->SetText(vtkCornerAnnotation::LowerLeft,
                  fmt::format("red: compressive ({}), blue: tensile ({})\n"
                              "tube radius grows with the force's size",
                              t.compressive, t.tensile)
                      .c_str());
  corner->SetMaximumFontSize(std::max(12, renderer->GetRenderWindow()->GetSize()[1] / 32));
  corner->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
  corner->GetTextProperty()->ShadowOff();
  renderer->AddViewProp(corner);
}

void save_png(vtkRenderWindow* window, const std::string& png) {
  const std::filesystem::path target(png);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  const std::string temporary = fmt::format("{}.tmp.{}.png", png, ::getpid());
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(temporary.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->SetCompressionLevel(9);  // smallest file; the time goes to drawing anyway
  writer->Write();
  if (writer->GetErrorCode() != vtkErrorCode::NoError) {
    std::remove(temporary.c_str());
    throw RunError(fmt::format("writing {} failed: {}", png,
                               vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode())));
  }
  if (std::rename(temporary.c_str(), png.c_str()) != 0) {
    const int err = errno;
    std::remove(temporary.c_str());
    throw RunError(fmt::format("cannot rename {} to {}: {}", temporary, png, std::strerror(err)));
  }
}

}  // namespace

void write_picture(const Frame& f, const PictureOptions& o, const std::string& png) {
  const double radius = mean_radius(f);
  const ContactTubes tubes = contact_lines(f, radius);
  const auto colours = force_colours(tubes.max_force);

  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(o.width, o.height);
  window->SetAlphaBitPlanes(1);  // depth peeling sorts the translucent spheres
  window->SetMultiSamples(0);
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  renderer->SetBackground(1.0, 1.0, 1.0);
  renderer->SetUseDepthPeeling(1);
  renderer->SetMaximumNumberOfPeels(12);
  renderer->SetOcclusionRatio(0.02);
  renderer->UseFXAAOn();

  add_particles(renderer, f, o.sphere_opacity, o.colour_by_fragment);
  add_contacts(renderer, tubes, colours);
  if (o.platens) {
    add_walls(renderer, f.platens);
    add_walls(renderer, f.target);
  }
  add_corner_text(renderer, f, tubes);
  // The colour bar in a strip of its own on the right, so it never covers the granule.
  renderer->SetViewport(0.0, 0.0, 0.82, 1.0);
  vtkNew<vtkRenderer> strip;
  strip->SetViewport(0.82, 0.0, 1.0, 1.0);
  strip->SetBackground(1.0, 1.0, 1.0);
  window->AddRenderer(strip);
  add_colour_bar(strip, colours);

  // A three-quarter view from slightly above, z (the loading axis) up, so the platens lie
  // horizontal as on a press.
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetPosition(0.0, -1.0, 0.0);
  camera->SetViewUp(0.0, 0.0, 1.0);
  renderer->ResetCamera();
  camera->Azimuth(35);
  camera->Elevation(25);
  camera->OrthogonalizeViewUp();
  renderer->ResetCamera();
  camera->Zoom(1.25);
  window->Render();
  save_png(window, png);
}

}  // namespace agglo::render
