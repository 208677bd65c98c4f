"""Reading an mdem run folder from Python: the one reader behind viz/scripts/figures.py and fig6.py.

    from mdem_run import Run
    run = Run("runs/alpha5")
    run.alpha, run.history["eps11"], run.band_json["angle_deg"]
    final = run.stage_snapshots()[-1]          # a Snapshot (particles_NNNN.vtu)
    final.points[:, 0], final["rotation_deg"], final.field["eps11"]

Everything is numpy. history.csv and bands.csv are read whole (comment lines '#' skipped, then
a header); the particle snapshots come from the .pvd collection in its order, each .vtu read with
VTK's XML reader (python3-vtk9, or the VTK inside ParaView's Python). Points are in id order; the
arrays keep the files' names, units and signs (FIELDS.md of the run folder documents them).
"""
import csv
import json
import os
import xml.etree.ElementTree as ET

import numpy as np

try:  # Python >= 3.11
    import tomllib
except ImportError:  # pragma: no cover - older Pythons: the scene is then read from summary.json only
    tomllib = None


def read_csv_columns(path):
    """A CSV with '#' comment lines before its header, as {column: float ndarray}."""
    with open(path, newline="") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        raise ValueError("%s: no header" % path)
    header, data = rows[0], rows[1:]
    table = np.array([[float(v) for v in r] for r in data], dtype=float).reshape(len(data), len(header))
    return {name: table[:, k] for k, name in enumerate(header)}


def read_pvd(path):
    """The (timestep, absolute .vtu path) pairs of a .pvd collection, in file order."""
    root = ET.parse(path).getroot()
    base = os.path.dirname(os.path.abspath(path))
    out = []
    for ds in root.iter("DataSet"):
        out.append((float(ds.get("timestep", "nan")), os.path.join(base, ds.get("file"))))
    return out


def read_vtu(path):
    """points (n x 3), point arrays {name: ndarray}, field data {name: scalar or ndarray}."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid is None or grid.GetPoints() is None:
        raise IOError("%s: no points (not a readable .vtu?)" % path)
    points = vtk_to_numpy(grid.GetPoints().GetData()).astype(float)
    pd = grid.GetPointData()
    arrays = {}
    for k in range(pd.GetNumberOfArrays()):
        a = pd.GetAbstractArray(k)
        arrays[a.GetName()] = vtk_to_numpy(a)
    fd = grid.GetFieldData()
    field = {}
    for k in range(fd.GetNumberOfArrays()):
        a = fd.GetAbstractArray(k)
        if a is None or not hasattr(a, "GetNumberOfComponents") or a.GetDataTypeAsString() == "string":
            continue
        v = vtk_to_numpy(a)
        field[a.GetName()] = v.item() if v.size == 1 else v
    return points, arrays, field


class Snapshot:
    """One particles_NNNN.vtu: .points, .arrays, .field, .index (NNNN), .path; s["name"] = s.arrays."""

    def __init__(self, path, index):
        self.path = path
        self.index = index
        self.points, self.arrays, self.field = read_vtu(path)

    def __getitem__(self, name):
        try:
            return self.arrays[name]
        except KeyError:
            raise KeyError("%s has no point array '%s' (it has: %s)"
                           % (self.path, name, ", ".join(sorted(self.arrays)))) from None

    def __contains__(self, name):
        return name in self.arrays

    @property
    def x(self):
        return self.points[:, 0]

    @property
    def y(self):
        return self.points[:, 1]

    @property
    def eps11(self):
        return float(self.field.get("eps11", np.nan))

    @property
    def stage(self):
        return int(self.field.get("stage", -1))

    @property
    def inner(self):
        """True for specimen discs (not membrane)."""
        return self["membrane"] == 0


class Run:
    """An mdem run folder. Files are read lazily, each once."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError("%s: not a run folder" % path)
        self.name = os.path.basename(os.path.normpath(self.path))
        self._cache = {}
        self._snapshots = {}

    def file(self, name):
        return os.path.join(self.path, name)

    def has(self, name):
        return os.path.exists(self.file(name))

    def _once(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def history(self):
        """history.csv as {column: ndarray}."""
        return self._once("history", lambda: read_csv_columns(self.file("history.csv")))

    @property
    def summary(self):
        """summary.json ({} if absent: a run still going)."""
        def load():
            try:
                with open(self.file("summary.json")) as f:
                    return json.load(f)
            except (OSError, ValueError):
                return {}
        return self._once("summary", load)

    @property
    def scene(self):
        """scene.toml as a dict ({} if absent or unreadable)."""
        def load():
            if tomllib is None:
                return {}
            try:
                with open(self.file("scene.toml"), "rb") as f:
                    return tomllib.load(f)
            except (OSError, ValueError):
                return {}
        return self._once("scene", load)

    @property
    def alpha(self):
        """The rolling-resistance coefficient: summary.json, else scene.toml [contact] alpha; None."""
        if "alpha" in self.summary:
            return float(self.summary["alpha"])
        a = self.scene.get("contact", {}).get("alpha")
        return None if a is None else float(a)

    @property
    def label(self):
        a = self.alpha
        return "α = %g" % a if a is not None else self.name

    @property
    def band_json(self):
        """band.json: the main shear band and the observation bands."""
        def load():
            with open(self.file("band.json")) as f:
                return json.load(f)
        return self._once("band_json", load)

    @property
    def bands(self):
        """bands.csv as {column: ndarray}: one row per (snapshot, band)."""
        return self._once("bands", lambda: read_csv_columns(self.file("bands.csv")))

    def band_rows(self, snapshot):
        """bands.csv rows of one snapshot number as {column: ndarray} ordered by band."""
        b = self.bands
        sel = np.flatnonzero(b["snapshot"] == snapshot)
        sel = sel[np.argsort(b["band"][sel])]
        return {k: v[sel] for k, v in b.items()}

    @property
    def pvd(self):
        """(timestep = eps11 in %, path) of particles.pvd."""
        return self._once("pvd", lambda: read_pvd(self.file("particles.pvd")))

    def snapshot(self, k):
        """The k-th dataset of particles.pvd (read once, then kept)."""
        if k not in self._snapshots:
            path = self.pvd[k][1]
            stem = os.path.splitext(os.path.basename(path))[0]
            index = int(stem.rsplit("_", 1)[-1]) if stem.rsplit("_", 1)[-1].isdigit() else k
            self._snapshots[k] = Snapshot(path, index)
        return self._snapshots[k]

    def snapshots(self):
        return [self.snapshot(k) for k in range(len(self.pvd))]

    def stage_snapshots(self):
        """The snapshots of the stages (field data stage >= 0), in order of eps11."""
        s = [x for x in self.snapshots() if x.stage >= 0]
        return sorted(s, key=lambda x: x.eps11)

    @property
    def complete(self):
        """True when the run and its analysis are done (summary.json and bands.csv written)."""
        return self.has("summary.json") and self.has("bands.csv") and self.has("band.json")
