#!/usr/bin/env pvpython
"""Force chains of an Agglo run in ParaView: the particles as translucent spheres (Glyph, sphere,
scaled by `radius` with factor 2: ParaView's sphere glyph has radius 0.5), the contacts as tubes
coloured by `normal_force` (blue tensile, red compressive, a colour map symmetric about zero), the
platens as faint squares, and the time in a corner.

For users who have ParaView (5.10 or later); the tests do not run it (on Debian 12 the
python3-paraview package conflicts with libvtk9-dev, which Agglo builds against).

  pvpython apps/render/paraview_forcechains.py out/demo/vtk              # opens, last frame
  pvpython apps/render/paraview_forcechains.py out/demo/vtk --out a.png  # saves a picture
  (without a display: xvfb-run -a pvpython ...)

In the ParaView GUI: View > Python Shell > Run Script, after setting FRAME_DIR below, builds the
same pipeline, which the time slider then plays frame by frame.
"""
import argparse
import os
import sys

from paraview import simple as pv

FRAME_DIR = "out/demo/vtk"  # used when run from the GUI's Python shell, without arguments


def last_time(source):
    # A property object for many frames, a bare number for one, empty for none.
    steps = source.TimestepValues
    try:
        steps = list(steps)
    except TypeError:
        steps = [steps]
    return float(steps[-1]) if steps else 0.0


def build(frame_dir):
    for name in ("particles.pvd", "contacts.pvd"):
        if not os.path.isfile(os.path.join(frame_dir, name)):
            sys.exit(f"paraview_forcechains: {frame_dir} has no {name} (is it an Agglo vtk/ folder?)")
    view = pv.GetActiveViewOrCreate("RenderView")
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView 5.10+: let Background apply
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 0
    view.EnableRenderOnInteraction = 0

    particles = pv.PVDReader(registrationName="particles.pvd",
                             FileName=os.path.join(frame_dir, "particles.pvd"))
    contacts = pv.PVDReader(registrationName="contacts.pvd",
                            FileName=os.path.join(frame_dir, "contacts.pvd"))

    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    time = last_time(particles)
    scene.AnimationTime = time
    particles.UpdatePipeline(time)
    contacts.UpdatePipeline(time)

    # Spheres of their true size: the glyph's radius 0.5 scaled by 2 x radius.
    spheres = pv.Glyph(registrationName="spheres", Input=particles, GlyphType="Sphere")
    spheres.OrientationArray = ["POINTS", "No orientation array"]
    spheres.ScaleArray = ["POINTS", "radius"]
    spheres.ScaleFactor = 2.0
    spheres.GlyphMode = "All Points"
    spheres.GlyphType.ThetaResolution = 16
    spheres.GlyphType.PhiResolution = 12
    shown = pv.Show(spheres, view)
    shown.ColorArrayName = ["POINTS", ""]  # a plain colour
    shown.DiffuseColor = [0.72, 0.74, 0.78]
    shown.AmbientColor = [0.72, 0.74, 0.78]
    shown.Opacity = 0.25

    # Tubes a tenth of the mean radius thick, coloured by the signed normal force (cell data).
    r_min, r_max = particles.PointData["radius"].GetRange()
    chains = pv.Tube(registrationName="force chains", Input=contacts)
    chains.Radius = 0.1 * 0.5 * (r_min + r_max)
    chains.NumberofSides = 10
    tubes = pv.Show(chains, view)
    pv.ColorBy(tubes, ("CELLS", "normal_force"))
    lut = pv.GetColorTransferFunction("normal_force")
    lut.ApplyPreset("Cool to Warm", True)
    f_lo, f_hi = contacts.CellData["normal_force"].GetRange() if contacts.CellData.GetArray(
        "normal_force") else (0.0, 0.0)
    f = max(abs(f_lo), abs(f_hi)) or 1.0
    lut.RescaleTransferFunction(-f, f)
    lut.AutomaticRescaleRangeMode = "Never"  # keep the map symmetric as the frames play
    tubes.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "normal force (N)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    bar.TitleFontSize = 14
    bar.LabelFontSize = 12

    platens_pvd = os.path.join(frame_dir, "platens.pvd")
    if os.path.isfile(platens_pvd):
        platens = pv.PVDReader(registrationName="platens.pvd", FileName=platens_pvd)
        walls = pv.Show(platens, view)
        walls.ColorArrayName = ["POINTS", ""]
        walls.Opacity = 0.12
        walls.DiffuseColor = [0.55, 0.58, 0.62]

    clock = pv.AnnotateTimeFilter(registrationName="time", Input=particles)
    clock_shown = pv.Show(clock, view)
    clock_shown.WindowLocation = "Upper Left Corner"
    clock_shown.Color = [0.1, 0.1, 0.1]
    clock_shown.FontSize = 14
    try:
        clock.Format = "t = {time:.4g} s"  # ParaView 5.10+ (Python format)
    except Exception:
        clock.Format = "t = %.4g s"

    view.ResetCamera()
    camera = view.GetActiveCamera()
    camera.Azimuth(35)
    camera.Elevation(25)
    camera.OrthogonalizeViewUp()
    view.ResetCamera()
    return view


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("frames", nargs="?", default=FRAME_DIR, help="an Agglo vtk/ folder")
    parser.add_argument("--out", help="save a PNG instead of only building the pipeline")
    parser.add_argument("--size", default="1200x900", help="picture size, WIDTHxHEIGHT")
    # The GUI's Python shell has no command line: FRAME_DIR then.
    args = parser.parse_args(sys.argv[1:] if getattr(sys, "argv", None) else [])
    view = build(args.frames)
    if args.out:
        width, height = (int(v) for v in args.size.lower().split("x"))
        pv.SaveScreenshot(args.out, view, ImageResolution=[width, height])
        print(f"paraview_forcechains: wrote {args.out}")
    else:
        pv.Render(view)


if __name__ == "__main__":
    main()
