#!/usr/bin/env pvpython
"""Force chains of an Agglo run in ParaView, drawn as `agglo-render` draws them
(apps/render/picture.cpp): z (the loading axis) up with the platens horizontal, the particles
as translucent spheres of their true size, one tube per interacting pair with a radius from 0.06
of the mean particle radius at zero force to 0.4 at the frame's largest |normal_force|, coloured
light to dark red where it pushes and light to dark blue where it pulls, over -max..max.

  pvpython apps/render/paraview_forcechains.py out/demo/compress/vtk                # last frame
  pvpython apps/render/paraview_forcechains.py out/demo/compress/vtk --out a.png    # a picture
  pvpython apps/render/paraview_forcechains.py out/demo/compress/vtk --frame 20 --out b.png
  pvpython apps/render/paraview_forcechains.py out/demo/compress/vtk --state s.pvsm # a state file
  pvpython apps/render/paraview_forcechains.py out/impact/vtk --colour fragment      # an impact
  (without a display: xvfb-run -a pvpython ...)

The force scale (tube radius and colour range) is taken from the frame shown (the last, or
--frame) and kept for every frame, so the time slider, which steps through the run's frames,
shows the forces grow and relax against one scale; a force above it keeps the thickest tube
and the darkest colour.

apps/render/forcechains.pvsm is this pipeline saved by --state on the demo's frames, with the
data paths relative to the repository root: in the GUI, File > Load State, and either start
ParaView in the repository root or choose "Search files under specified directory" and give a
run's vtk/ folder (its scale stays the demo's; run this script with --state for a run's own).
In the GUI's Python shell (View > Python Shell > Run Script) the script builds the pipeline on
FRAME_DIR below.

Checked with Debian 12's pvpython 5.11.0, its packages unpacked with dpkg -x and run under
xvfb-run by scripts/paraview-check, against agglo-render's picture of the demo's last frame:
the same view, tubes and colours. The tests do not run it: Debian's python3-paraview conflicts
with python3-vtk9, which libvtk9-dev, Agglo's VTK, depends on.
"""
import argparse
import importlib.util
import math
import os
import sys

from paraview import servermanager
from paraview import simple as pv
from paraview.vtk import vtkCamera

FRAME_DIR = "out/demo/compress/vtk"  # used when run from the GUI's Python shell, without arguments

# agglo-render's choices, so that both programs show the same picture.
SPHERE_COLOUR = [0.72, 0.74, 0.78]
# agglo-render draws its spheres at 0.25; ParaView's depth peeling blends every sphere along a line
# of sight, and needs 0.15 for the chains to show as much (about the same share of red and of blue
# pixels over the granule in both pictures of the demo's last frame).
SPHERE_OPACITY = 0.15
PLATEN_COLOUR, PLATEN_EDGE_COLOUR, PLATEN_OPACITY = [0.55, 0.58, 0.62], [0.35, 0.37, 0.40], 0.12
TUBE_RADIUS_AT_ZERO_FORCE, TUBE_RADIUS_AT_LARGEST_FORCE = 0.06, 0.40  # of the mean radius
TEXT_COLOUR = [0.1, 0.1, 0.1]
CAMERA_AZIMUTH, CAMERA_ELEVATION, CAMERA_ZOOM = 35.0, 25.0, 1.25


def time_steps(source):
    # A property object for many frames, a bare number for one, empty for none.
    steps = source.TimestepValues
    try:
        return [float(t) for t in steps]
    except TypeError:
        return [float(steps)]


def largest_force(contacts):
    forces = contacts.CellData.GetArray("normal_force")
    if forces is None:
        return 0.0
    lo, hi = forces.GetRange()
    return max(abs(lo), abs(hi))


def mean_radius(particles):
    radii = servermanager.Fetch(particles).GetPointData().GetArray("radius")
    if radii is None:
        sys.exit("paraview_forcechains: the particles have no 'radius' array")
    n = radii.GetNumberOfTuples()
    return sum(radii.GetValue(i) for i in range(n)) / n if n else 1.0


def fragment_colours(count):
    """agglo-render's colours by fragment (apps/render/picture.cpp): hues spread by the golden
    ratio from a steady blue for id 0, at saturation 0.75 and value 0.9, one per id."""
    lut = pv.GetColorTransferFunction("fragment")
    points = []
    for k in range(count):
        hue = (0.6 + 0.618033988749895 * k) % 1.0
        h6 = hue * 6.0
        c = 0.9 * 0.75
        x = c * (1.0 - abs(h6 % 2.0 - 1.0))
        m = 0.9 - c
        pick = [(c, x, 0), (x, c, 0), (0, c, x), (0, x, c), (x, 0, c), (c, 0, x)][int(h6) % 6]
        points += [float(k)] + [v + m for v in pick]
    if count == 1:
        points += [1.0] + points[1:4]
    lut.RGBPoints = points
    lut.Discretize = 1
    lut.NumberOfTableValues = max(count, 1)
    lut.ColorSpace = "RGB"
    lut.RescaleOnVisibilityChange = 0
    lut.AutomaticRescaleRangeMode = "Never"
    return lut


def force_colours(m):
    """agglo-render's map over -m..m: a jump at zero, so that a weak compressive force is still a
    light red and a weak tensile one a light blue, not the grey middle of a diverging map."""
    zero = 1e-9 * m
    lut = pv.GetColorTransferFunction("normal_force")
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [-m, 0.03, 0.19, 0.58,
                     -zero, 0.55, 0.75, 1.00,
                     zero, 1.00, 0.66, 0.50,
                     m, 0.70, 0.02, 0.02]
    lut.AutomaticRescaleRangeMode = "Never"  # one scale for all frames
    lut.ScalarRangeInitialized = 1.0
    return lut


def place_camera(view, bounds):
    """agglo-render's camera: looking along +y with z up, turned 35 degrees about z and raised
    25 degrees, at the distance where the scene's bounding sphere fills a 30 degree view, then
    zoomed by 1.25. Set as view properties so that a saved state keeps it."""
    turn = vtkCamera()
    turn.SetFocalPoint(0.0, 0.0, 0.0)
    turn.SetPosition(0.0, -1.0, 0.0)
    turn.SetViewUp(0.0, 0.0, 1.0)
    turn.Azimuth(CAMERA_AZIMUTH)
    turn.Elevation(CAMERA_ELEVATION)
    turn.OrthogonalizeViewUp()
    towards_camera = turn.GetPosition()
    centre = [0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)]
    radius = 0.5 * math.sqrt(sum((bounds[2 * i + 1] - bounds[2 * i]) ** 2 for i in range(3)))
    distance = (radius or 1.0) / math.sin(math.radians(30.0) / 2)
    view.CameraFocalPoint = centre
    view.CameraPosition = [c + distance * d for c, d in zip(centre, towards_camera)]
    view.CameraViewUp = list(turn.GetViewUp())
    view.CameraViewAngle = 30.0 / CAMERA_ZOOM  # vtkCamera::Zoom narrows the angle by the factor
    view.CameraParallelProjection = 0


def union(a, b):
    if a[0] > a[1]:  # empty
        return list(b)
    if b[0] > b[1]:
        return list(a)
    return [min(a[i], b[i]) if i % 2 == 0 else max(a[i], b[i]) for i in range(6)]


def show_text(source, view, location):
    shown = pv.Show(source, view)
    shown.WindowLocation = location
    shown.Justification = "Left"
    shown.Color = TEXT_COLOUR
    shown.FontSize = 16
    shown.Shadow = 0
    return shown


def annotate(particles, contacts, view):
    """agglo-render's corner text, updated frame by frame. Python Annotation needs numpy (Debian's
    paraview has it through python3-matplotlib); without numpy, the time and a fixed legend."""
    size_legend = "tube radius grows with the force's size"
    if importlib.util.find_spec("numpy") is None:
        clock = pv.AnnotateTimeFilter(registrationName="time", Input=particles)
        clock.Format = "t = {time:.4g} s"  # ParaView 5.10+: a Python format
        show_text(clock, view, "Upper Left Corner")
        legend = pv.Text(registrationName="legend")
        legend.Text = "red: compressive, blue: tensile\n" + size_legend
        show_text(legend, view, "Lower Left Corner")
        return
    # Expressions in ParaView's Python Annotation: arrays by name, t_value the frame's time.
    strain = "'    strain %.4f' % strain[0]" if "strain" in particles.FieldData.keys() else "''"
    clock = pv.PythonAnnotation(registrationName="time", Input=particles,
                                ArrayAssociation="Field Data")
    clock.Expression = (f"'t = %.4g s' % t_value + {strain}"
                        " + '\\n%d particles' % input.GetNumberOfPoints()")
    show_text(clock, view, "Upper Left Corner")
    legend = pv.PythonAnnotation(registrationName="legend", Input=contacts,
                                 ArrayAssociation="Cell Data")
    legend.Expression = ("'%d contacts: red compressive (%d), blue tensile (%d)' % ("
                         "len(normal_force), (normal_force >= 0).sum(), (normal_force < 0).sum())"
                         f' + "\\n{size_legend}"')
    show_text(legend, view, "Lower Left Corner")


def build(frame_dir, frame=None, colour="grey", opacity=None):
    for name in ("particles.pvd", "contacts.pvd"):
        if not os.path.isfile(os.path.join(frame_dir, name)):
            sys.exit(f"paraview_forcechains: {frame_dir} has no {name} "
                     "(is it an Agglo vtk/ folder?)")
    view = pv.GetActiveViewOrCreate("RenderView")
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView 5.10+: let Background apply
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 0
    view.UseFXAA = 1
    # One headlight, as in a bare VTK renderer: ParaView's light kit darkens the colours.
    view.UseLight = 0
    headlight = pv.AddLight(view=view)
    headlight.Coords = "Headlight"

    # Paths as given, so that a state saved from the repository root names its data relatively.
    particles = pv.PVDReader(registrationName="particles.pvd",
                             FileName=os.path.join(frame_dir, "particles.pvd"))
    contacts = pv.PVDReader(registrationName="contacts.pvd",
                            FileName=os.path.join(frame_dir, "contacts.pvd"))
    platens_pvd = os.path.join(frame_dir, "platens.pvd")
    platens = (pv.PVDReader(registrationName="platens.pvd", FileName=platens_pvd)
               if os.path.isfile(platens_pvd) else None)
    target_pvd = os.path.join(frame_dir, "target.pvd")  # an impact's wall
    target = (pv.PVDReader(registrationName="target.pvd", FileName=target_pvd)
              if os.path.isfile(target_pvd) else None)

    # The slider steps through the frames' own times, not evenly spaced times between them.
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.PlayMode = "Snap To TimeSteps"
    steps = time_steps(particles) or [0.0]
    if frame is not None and not 0 <= frame < len(steps):
        sys.exit(f"paraview_forcechains: no frame {frame}: the collection has {len(steps)}")
    time = steps[-1 if frame is None else frame]
    scene.AnimationTime = time
    for reader in (particles, contacts, platens, target):
        if reader:
            reader.UpdatePipeline(time)

    # Spheres of their true size: the glyph's radius 0.5 scaled by 2 x radius.
    many = particles.GetDataInformation().GetNumberOfPoints() > 5000
    spheres = pv.Glyph(registrationName="spheres", Input=particles, GlyphType="Sphere")
    spheres.OrientationArray = ["POINTS", "No orientation array"]
    spheres.ScaleArray = ["POINTS", "radius"]
    spheres.ScaleFactor = 2.0
    spheres.GlyphMode = "All Points"
    spheres.GlyphType.ThetaResolution = 12 if many else 20
    spheres.GlyphType.PhiResolution = 8 if many else 14
    shown = pv.Show(spheres, view)
    if colour == "fragment":
        if "fragment" not in particles.PointData.keys():
            sys.exit("paraview_forcechains: --colour fragment needs the particles' 'fragment' "
                     "array (agglo-impact's frames have it)")
        pv.ColorBy(shown, ("POINTS", "fragment"))
        count = int(particles.PointData["fragment"].GetRange()[1]) + 1
        shown.LookupTable = fragment_colours(count)
        shown.Opacity = 1.0 if opacity is None else opacity  # as agglo-render: opaque unless told
    else:
        shown.ColorArrayName = ["POINTS", ""]  # a plain colour
        shown.DiffuseColor = shown.AmbientColor = SPHERE_COLOUR
        shown.Opacity = SPHERE_OPACITY if opacity is None else opacity
    # Only each sphere's near side: its far side would be one more layer over the tubes inside.
    shown.BackfaceRepresentation = "Cull Backface"

    # The tube filter sizes tubes from point data, but a particle's centre is shared by all its
    # contacts: Shrink with factor 1 gives every contact its own two points, to which its cell
    # data then passes unmixed.
    scale = largest_force(contacts) or 1.0
    radius = mean_radius(particles)
    own_ends = pv.Shrink(registrationName="contacts apart", Input=contacts, ShrinkFactor=1.0)
    lines = pv.ExtractSurface(registrationName="contact lines", Input=own_ends)
    per_point = pv.CellDatatoPointData(registrationName="contact forces at ends", Input=lines)
    per_point.PassCellData = 1
    tube_radius = pv.Calculator(registrationName="tube radius", Input=per_point)
    tube_radius.AttributeType = "Point Data"
    tube_radius.ResultArrayName = "tube_radius"
    share = f"min(abs(normal_force) / {scale:.9g}, 1)"
    growth = TUBE_RADIUS_AT_LARGEST_FORCE - TUBE_RADIUS_AT_ZERO_FORCE
    tube_radius.Function = f"{radius:.9g} * ({TUBE_RADIUS_AT_ZERO_FORCE} + {growth:.2f} * {share})"
    chains = pv.Tube(registrationName="force chains", Input=tube_radius)
    chains.Scalars = ["POINTS", "tube_radius"]
    chains.VaryRadius = "By Absolute Scalar"  # the radius is the scalar itself
    chains.NumberofSides = 10
    chains.Capping = 1
    tubes = pv.Show(chains, view)
    pv.ColorBy(tubes, ("POINTS", "normal_force"))
    tubes.LookupTable = lut = force_colours(scale)
    tubes.Specular = 0.3
    tubes.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "f_n (N)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = TEXT_COLOUR
    bar.TitleFontSize = 16
    bar.LabelFontSize = 14
    bar.HorizontalTitle = 1
    bar.RangeLabelFormat = bar.LabelFormat = "%-#.2g"
    bar.AutomaticLabelFormat = 0
    bar.UseCustomLabels = 1  # agglo-render's five labels: -max, -max/2, 0, max/2, max
    bar.CustomLabels = [-0.5 * scale, 0.0, 0.5 * scale]
    bar.AddRangeLabels = 1
    # At the right edge, right of the granule as agglo-render's strip, with the labels on the
    # bar's left so that a larger font (a screenshot larger than the view) grows into the picture.
    bar.WindowLocation = "Any Location"
    bar.Position = [0.93, 0.1]
    bar.ScalarBarLength = 0.8
    bar.TextPosition = "Ticks left/bottom, annotations right/top"
    bar.TitleJustification = "Right"

    bounds = union(spheres.GetDataInformation().GetBounds(),
                   chains.GetDataInformation().GetBounds())
    for reader in (platens, target):
        if reader:
            walls = pv.Show(reader, view)
            walls.Representation = "Surface With Edges"
            walls.ColorArrayName = ["POINTS", ""]
            walls.DiffuseColor = walls.AmbientColor = PLATEN_COLOUR
            walls.EdgeColor = PLATEN_EDGE_COLOUR
            walls.Opacity = PLATEN_OPACITY
            bounds = union(bounds, reader.GetDataInformation().GetBounds())

    annotate(particles, contacts, view)
    place_camera(view, bounds)
    return view


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("frames", nargs="?", default=FRAME_DIR, help="an Agglo vtk/ folder")
    parser.add_argument("--frame", type=int, help="which frame to show, from 0 (default: the last)")
    parser.add_argument("--out", help="save a PNG of the frame shown")
    parser.add_argument("--size", default="1200x900", help="picture size, WIDTHxHEIGHT")
    parser.add_argument("--state", help="save the pipeline as a ParaView state file (.pvsm)")
    parser.add_argument("--colour", choices=["grey", "fragment"], default="grey",
                        help="the particles' colour: grey, or each fragment of an impact its own "
                             "(opaque unless --opacity says otherwise)")
    parser.add_argument("--opacity", type=float,
                        help=f"the spheres' opacity, 0..1 (default: {SPHERE_OPACITY}, 1 by fragment)")
    # The GUI's Python shell has no command line: FRAME_DIR then.
    args = parser.parse_args(sys.argv[1:] if getattr(sys, "argv", None) else [])
    width, height = (int(v) for v in args.size.lower().split("x"))
    if args.opacity is not None and not 0.0 <= args.opacity <= 1.0:
        parser.error(f"--opacity {args.opacity}: must be within 0..1")
    view = build(args.frames, args.frame, args.colour, args.opacity)
    if args.state or args.out:
        # The picture's size, so that the text keeps its size in points (a screenshot larger
        # than the view scales the fonts up with it); the GUI keeps its own view size.
        view.ViewSize = [width, height]
    if args.state:
        pv.SaveState(args.state)
        print(f"paraview_forcechains: wrote {args.state}")
    if args.out:
        pv.SaveScreenshot(args.out, view, ImageResolution=[width, height])
        print(f"paraview_forcechains: wrote {args.out}")
    if not (args.state or args.out):
        pv.Render(view)


if __name__ == "__main__":
    main()
