"""Open an mdem run folder in ParaView: discs to scale, coloured by rotation, the whole time series.

    pvpython viz/paraview/open_run.py RUN                        # an interactive window
    pvpython viz/paraview/open_run.py RUN --state run.pvsm       # save a state, then: paraview --state=run.pvsm
    pvpython viz/paraview/open_run.py RUN --screenshot run.png   # one picture at the final stage
    xvfb-run -a pvbatch viz/paraview/open_run.py RUN --screenshot run.png   # the same, headless

In the ParaView GUI (View -> Python Shell):
    exec(open("viz/paraview/open_run.py").read()); open_run("runs/alpha5")

The pipeline: particles.pvd (the reader, its time steps are the strain stages eps11 = 0 ... 5.5 %)
shown as Point Gaussian circles of radius `radius` (each disc at its true size in the x-y
plane; --glyphs: sphere glyphs of that radius instead, a "discs" filter), coloured by `rotation_deg` (counter-clockwise positive, a diverging
map symmetric about 0); "stage" (a text of eps11, eps_v and the stress ratio from the field
data); contacts.pvd (hidden; line cells coloured by normal_force: the force chains). Recolour the
discs by any array of the run's FIELDS.md with the colour-by menu; step through the stages with
the time controls. Needs ParaView 5.10 or later.
"""
import math
import os
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, GetColorTransferFunction,
                             GetScalarBar, Glyph, Hide, OpenDataFile, PythonAnnotation, Render,
                             RenameSource, SaveScreenshot, SaveState, SetActiveSource, Show)


def show_discs(reader, view):
    """The discs at their true radius: the Point Gaussian representation, a flat circle per point
    of radius `radius` (m) (ten times faster than sphere glyphs in Mesa; the same pixels)."""
    d = Show(reader, view)
    d.SetRepresentationType("Point Gaussian")
    d.ShaderPreset = "Plain circle"
    d.ScaleByArray = 1
    d.SetScaleArray = ["POINTS", "radius"]
    d.UseScaleFunction = 0            # the array's value is the radius
    d.GaussianRadius = 1.0
    return d


def _glyphs(reader):
    """Sphere glyphs of radius `radius`: geometry, for filters or export (slower to draw)."""
    g = Glyph(Input=reader, GlyphType="Sphere")
    g.GlyphType.Radius = 1.0          # unit sphere, scaled by `radius` (m): the disc's outline
    g.GlyphType.ThetaResolution = 32
    g.GlyphType.PhiResolution = 8
    g.OrientationArray = ["POINTS", "No orientation array"]
    g.ScaleArray = ["POINTS", "radius"]
    g.ScaleFactor = 1.0
    g.GlyphMode = "All Points"
    return g


def open_run(run, colour="rotation_deg", limit_deg=20.0, size=None, glyphs=False):
    """Build the pipeline for the run folder `run` in the active render view (resized to `size`
    pixels if given); returns the view. glyphs: sphere glyphs instead of Point Gaussian."""
    run = os.path.abspath(run)
    pvd = os.path.join(run, "particles.pvd")
    if not os.path.exists(pvd):
        raise FileNotFoundError("%s: no particles.pvd (not an mdem run folder?)" % run)
    name = os.path.basename(run)
    view = GetActiveViewOrCreate("RenderView")
    if size:
        view.ViewSize = list(size)

    particles = OpenDataFile(pvd)
    RenameSource("%s particles.pvd" % name, particles)
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    times = list(particles.TimestepValues) if particles.TimestepValues else [0.0]
    final = times[-1]
    scene.AnimationTime = final
    particles.UpdatePipeline(final)

    contacts = None
    cpvd = os.path.join(run, "contacts.pvd")
    if os.path.exists(cpvd):
        contacts = OpenDataFile(cpvd)
        RenameSource("%s contacts.pvd" % name, contacts)
        cshow = Show(contacts, view)
        ColorBy(cshow, ("CELLS", "normal_force"))
        clut = GetColorTransferFunction("normal_force")
        clut.ApplyPreset("Inferno (matplotlib)", True)
        cshow.RescaleTransferFunctionToDataRange(False, True)
        cshow.LineWidth = 1.5
        Hide(contacts, view)

    if glyphs:
        discs = _glyphs(particles)
        RenameSource("%s discs" % name, discs)
        shown = Show(discs, view)
        shown.Ambient = 1.0           # flat colours: the value, not the lighting
        shown.Diffuse = 0.0
    else:
        discs = particles
        shown = show_discs(particles, view)
    ColorBy(shown, ("POINTS", colour))
    lut = GetColorTransferFunction(colour)
    if colour.startswith("rotation"):
        lut.ApplyPreset("Cool to Warm", True)
        if limit_deg:
            lim = limit_deg if colour.endswith("_deg") else math.radians(limit_deg)
        else:
            r = particles.PointData[colour].GetRange(0)
            lim = max(abs(r[0]), abs(r[1])) or 1.0
        lut.RescaleTransferFunction(-lim, lim)
        lut.AutomaticRescaleRangeMode = "Never"
    else:
        shown.RescaleTransferFunctionToDataRange(False, True)
    lut.NanColor = [0.6, 0.6, 0.6]
    shown.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = colour
    bar.ComponentTitle = ""
    bar.Orientation = "Horizontal"
    bar.WindowLocation = "Lower Center"

    label = PythonAnnotation(Input=particles)
    label.ArrayAssociation = "Field Data"
    label.Expression = ("'%s: eps11 = %%.2f %%%%, eps_v = %%.2f %%%%, sigma11/sigma22 = %%.3f' "
                        "%% (100 * eps11[0], 100 * epsv[0], stress_ratio[0])" % name)
    RenameSource("%s stage" % name, label)
    lshow = Show(label, view)
    lshow.FontSize = 11
    lshow.WindowLocation = "Upper Center"

    view.OrientationAxesVisibility = 0
    Render(view)                      # the first render resets the camera: fit it after
    b = discs.GetDataInformation().GetBounds()
    cx, cy = 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])
    view.InteractionMode = "2D"
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraPosition = [cx, cy, 10.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    w, h = view.ViewSize if view.ViewSize[0] > 0 else (560, 1000)
    view.CameraParallelScale = 0.5 * max(b[3] - b[2], (b[1] - b[0]) * h / w) * 1.12
    SetActiveSource(discs)
    Render(view)
    return view


def main(argv):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", nargs="?", help="run folder")
    ap.add_argument("--colour", default="rotation_deg", help="point array to colour the discs by")
    ap.add_argument("--limit", type=float, default=20.0,
                    help="colour range +-LIMIT for rotation arrays (default 20; 0: the data's)")
    ap.add_argument("--glyphs", action="store_true", help="sphere glyphs (geometry) instead of Point Gaussian")
    ap.add_argument("--state", help="save a ParaView state file (open it with paraview --state=FILE)")
    ap.add_argument("--screenshot", help="save a PNG of the final stage")
    ap.add_argument("--size", type=int, nargs=2, default=[560, 1000], help="screenshot size in pixels")
    a = ap.parse_args(argv)
    if not a.run:
        print(__doc__)
        return 2
    view = open_run(a.run, a.colour, a.limit, a.size if a.screenshot else None, a.glyphs)
    if a.screenshot:
        SaveScreenshot(a.screenshot, view, ImageResolution=a.size)
        print("open_run: wrote", a.screenshot)
    if a.state:
        SaveState(a.state)
        print("open_run: wrote", a.state)
    if not (a.screenshot or a.state):
        from paraview.simple import Interact
        Interact(view)
    return 0


if __name__ == "__main__" and len(sys.argv) > 1:
    # run as a script (pvpython/pvbatch); exec'd in the GUI's shell (no arguments) it only
    # defines open_run()
    code = main(sys.argv[1:])
    if "--screenshot" in sys.argv or "--state" in sys.argv:
        sys.stdout.flush()
        os._exit(code)  # headless: no render-window teardown (a GLX error there can give status 1)
    sys.exit(code)
