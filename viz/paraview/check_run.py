"""Does ParaView open an mdem run folder and render every field? (pvbatch script)

    xvfb-run -a pvbatch viz/paraview/check_run.py RUN OUTDIR

Opens RUN/particles.pvd and RUN/contacts.pvd with ParaView's own readers, steps through every time
step of each series and checks that every array FIELDS.md lists is there with the right number of
components and a finite range (point data of particles_NNNN.vtu, cell data of contacts_NNNN.vtu,
field data of both); then renders one PNG per particle field at the final time step (discs as
circles of their true radius, coloured by the field; vectors and tensors by their magnitude)
and one of the contacts coloured by normal_force, into OUTDIR. Prints one line per check and a
summary; exits 1 when an array is missing, has the wrong shape, or a render fails, 2 on bad usage.

Needs ParaView 5.10 or later (Debian 12: paraview + python3-paraview, xvfb + xauth for
xvfb-run). Not part of the normal CI: see docs/paraview.md.
"""
import math
import os
import re
import sys
import time

from paraview import servermanager
from paraview.simple import (ColorBy, CreateView, GetColorTransferFunction, GetScalarBar, Hide,
                             OpenDataFile, Render, ResetCamera, SaveScreenshot, Show, Text)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from open_run import show_discs  # noqa: E402  (one set-up of the disc representation for both scripts)

T0 = time.time()
# diverging colour maps with a fixed range +-value (the paper's classes: 10 deg, 3 %), so that a few
# outliers do not wash the picture out; other arrays span their data range
SYMMETRIC = {"rotation_deg": 20.0, "rotation": math.radians(20.0), "rotation_increment_deg": 10.0,
             "rotation_increment": math.radians(10.0), "volumetric_strain_increment": 0.06,
             "volumetric_strain": 0.06, "distance_from_band": 40.0, "angular_velocity": 1.0}
FAILURES = []


def log(msg):
    print("[%6.1f s] %s" % (time.time() - T0, msg), flush=True)


def check(ok, msg):
    log(("ok   " if ok else "FAIL ") + msg)
    if not ok:
        FAILURES.append(msg)
    return ok


def fields_md(path):
    """{'points': [(name, ncomp)], 'cells': [...], 'field': [...]} from the tables of FIELDS.md."""
    out = {"points": [], "cells": [], "field": []}
    where = None
    row = re.compile(r"^\|\s*`([^`]+)`\s*\|\s*([^|]*)\|\s*([^|]*)\|")
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                h = line.lower()
                if "field data" in h:
                    where = "field"
                elif "contacts" in h:
                    where = "cells"
                elif "particles" in h or "point data" in h:
                    where = "points"
                elif "bands.csv" in h or "history" in h:
                    where = None
                continue
            m = row.match(line)
            if m and where:
                comps = m.group(3).strip()
                n = int(comps.split()[0]) if comps[:1].isdigit() else 1
                if (m.group(1), n) not in out[where]:
                    out[where].append((m.group(1), n))
    return out


def array_info(arrays, name):
    """(ncomp, range of the magnitude or of the single component) or None if absent."""
    if name not in arrays.keys():
        return None
    a = arrays[name]
    n = a.GetNumberOfComponents()
    r = a.GetRange(-1) if n > 1 else a.GetRange(0)
    return n, r


def check_series(label, reader, wanted, field_wanted, kind):
    """Every wanted array at every time step of the reader."""
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    check(len(times) > 0, "%s: %d time steps (%s)" % (label, len(times), ", ".join("%g" % t for t in times)))
    npts = None
    for t in times:
        reader.UpdatePipeline(t)
        info = reader.GetDataInformation()
        arrays = reader.PointData if kind == "points" else reader.CellData
        missing, bad_shape, not_finite = [], [], []
        for name, ncomp in wanted:
            got = array_info(arrays, name)
            if got is None:
                missing.append(name)
            elif got[0] != ncomp:
                bad_shape.append("%s (%d components, FIELDS.md says %d)" % (name, got[0], ncomp))
            elif not all(math.isfinite(v) for v in got[1]):
                not_finite.append(name)
        fmissing = [name for name, _ in field_wanted if name not in reader.FieldData.keys()]
        n = info.GetNumberOfPoints() if kind == "points" else info.GetNumberOfCells()
        check(not missing and not bad_shape and not fmissing,
              "%s t = %g: %d %s, %d/%d arrays%s%s, %d/%d field data%s"
              % (label, t, n, kind, len(wanted) - len(missing) - len(bad_shape), len(wanted),
                 (" MISSING " + ", ".join(missing)) if missing else "",
                 (" BAD " + "; ".join(bad_shape)) if bad_shape else "",
                 len(field_wanted) - len(fmissing), len(field_wanted),
                 (" MISSING " + ", ".join(fmissing)) if fmissing else ""))
        if not_finite:
            # NaN is documented for some arrays (e.g. membrane discs): reported, not a failure
            log("note %s t = %g: range not finite (NaN where documented): %s" % (label, t, ", ".join(not_finite)))
        if kind == "points":
            if npts is not None:
                check(n == npts, "%s t = %g: same number of discs as the first step" % (label, t))
            npts = n
    return times


def fit_camera(view, source, t):
    """Parallel projection along -z, the specimen filling the height of the view."""
    source.UpdatePipeline(t)
    b = source.GetDataInformation().GetBounds()
    cx, cy = 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])
    view.InteractionMode = "2D"
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraPosition = [cx, cy, 10.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    w, h = view.ViewSize
    view.CameraParallelScale = 0.5 * max(b[3] - b[2], (b[1] - b[0]) * h / w) * 1.12


def colour_bar(display, lut, view, title):
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = [0, 0, 0]
    bar.LabelColor = [0, 0, 0]
    bar.Orientation = "Horizontal"
    bar.WindowLocation = "Lower Center"


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    run, out = argv
    os.makedirs(out, exist_ok=True)
    log("ParaView %s.%s.%s, run folder %s" % (servermanager.vtkSMProxyManager.GetVersionMajor(),
                                            servermanager.vtkSMProxyManager.GetVersionMinor(),
                                            servermanager.vtkSMProxyManager.GetVersionPatch(),
                                            os.path.abspath(run)))
    fmd = os.path.join(run, "FIELDS.md")
    if not check(os.path.exists(fmd), "FIELDS.md present"):
        return 1
    want = fields_md(fmd)
    log("FIELDS.md lists %d particle point arrays, %d contact cell arrays, %d field data arrays"
        % (len(want["points"]), len(want["cells"]), len(want["field"])))

    particles = OpenDataFile(os.path.join(run, "particles.pvd"))
    if not check(particles is not None, "particles.pvd opened (%s)" % type(particles).__name__):
        return 1
    times = check_series("particles.pvd", particles, want["points"], want["field"], "points")
    contacts = None
    if os.path.exists(os.path.join(run, "contacts.pvd")):
        contacts = OpenDataFile(os.path.join(run, "contacts.pvd"))
        if check(contacts is not None, "contacts.pvd opened"):
            check_series("contacts.pvd", contacts, want["cells"], [], "cells")

    # renders at the final time step
    final = times[-1]
    view = CreateView("RenderView")
    view.ViewSize = [560, 1000]
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.ViewTime = final
    shown = show_discs(particles, view)
    Render(view)  # the first render resets the camera: fit it afterwards
    fit_camera(view, particles, final)
    title = Text()
    tshow = Show(title, view)
    tshow.Color = [0, 0, 0]
    tshow.FontSize = 14
    tshow.WindowLocation = "Upper Center"
    eps = particles.FieldData["eps11"].GetRange(0)[0] if "eps11" in particles.FieldData.keys() else final / 100
    rendered = 0
    for name, ncomp in want["points"]:
        if array_info(particles.PointData, name) is None:
            continue
        try:
            ColorBy(shown, ("POINTS", name, "Magnitude") if ncomp > 1 else ("POINTS", name))
            lut = GetColorTransferFunction(name)
            if name in SYMMETRIC:
                lut.ApplyPreset("Cool to Warm", True)
                lut.RescaleTransferFunction(-SYMMETRIC[name], SYMMETRIC[name])
                lut.AutomaticRescaleRangeMode = "Never"
            else:
                lut.ApplyPreset("Viridis (matplotlib)", True)
                shown.RescaleTransferFunctionToDataRange(False, True)
            lut.NanColor = [0.6, 0.6, 0.6]
            colour_bar(shown, lut, view, name + (" (magnitude)" if ncomp > 1 else ""))
            title.Text = "%s  (eps11 = %.1f %%)" % (name, 100 * eps)
            path = os.path.join(out, "particles_%s.png" % name)
            Render(view)
            SaveScreenshot(path, view, ImageResolution=[560, 1000])
            ok = os.path.exists(path) and os.path.getsize(path) > 2000
            rendered += ok
            check(ok, "rendered %s (%s, %d bytes)" % (name, os.path.basename(path),
                                                      os.path.getsize(path) if os.path.exists(path) else 0))
            shown.SetScalarBarVisibility(view, False)
        except Exception as e:  # a field ParaView cannot colour by is a failure of the check
            check(False, "render %s: %s" % (name, e))
    if contacts is not None:
        Hide(particles, view)
        cshow = Show(contacts, view)
        try:
            cshow.LineWidth = 1.5
            ColorBy(cshow, ("CELLS", "normal_force"))
            lut = GetColorTransferFunction("normal_force")
            lut.ApplyPreset("Inferno (matplotlib)", True)
            cshow.RescaleTransferFunctionToDataRange(False, True)
            colour_bar(cshow, lut, view, "normal_force (N/m)")
            title.Text = "contacts: normal_force  (eps11 = %.1f %%)" % (100 * eps)
            path = os.path.join(out, "contacts_normal_force.png")
            Render(view)
            SaveScreenshot(path, view, ImageResolution=[560, 1000])
            check(os.path.getsize(path) > 2000, "rendered contacts normal_force (%s)" % os.path.basename(path))
        except Exception as e:
            check(False, "render contacts: %s" % e)
    log("%d particle fields rendered of %d listed; %d failure(s)" % (rendered, len(want["points"]), len(FAILURES)))
    if FAILURES:
        log("FAILED: " + "; ".join(FAILURES))
        return 1
    log("passed")
    return 0


def exit_now(code):
    """Leave without tearing down the render window: under xvfb-run, Xlib's error handler can
    turn a GLX error during that teardown into exit status 1 after everything passed."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    exit_now(main(sys.argv[1:]))
