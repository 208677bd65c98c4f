"""mdem studies as Snakemake workflows: what each run folder holds and the reference assembly it
starts from. Imported by workflow/Snakefile (and its rules); no Snakemake import here.

A run is a scene file and its `--set KEY=VALUE` overrides. `mdem check` gives the effective
scene (every value, defaults filled in), which

  - validates the run before any job starts (mdem's message names the key), and
  - gives the run's digest (the effective scene without run.threads): a Snakemake param, so a
    changed scene value reruns exactly the runs whose effective scene it changes, and
  - names its reference assembly: `mdem check` prints the file name the assembly is cached under
    (a hash of every value that shapes it, mdem/biaxial/reference.hpp). Runs with the same
    assembly share one `mdem prepare` job.
"""
import copy
import hashlib
import itertools
import json
import os
import re
import subprocess
import tomllib

SEED_KEY = "specimen.seed"


class StudyError(Exception):
    """A study that cannot be run (bad config, bad scene value); the message names the key."""


def toml_value(v):
    """A YAML value as the VALUE of `--set KEY=VALUE` (TOML). A string that reads as a number goes
    as written (YAML 1.1 reads 1e-5 as a string), other strings quoted."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        if re.fullmatch(r"[+-]?(\d[\d_]*)?\.?\d*([eE][+-]?\d+)?", v) and any(c.isdigit() for c in v):
            return v
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise StudyError("a value of type %s (%r) has no TOML form" % (type(v).__name__, v))


def overrides(mapping):
    """{KEY: VALUE} (YAML) -> [KEY=VALUE, ...] for --set"""
    if not isinstance(mapping or {}, dict):
        raise StudyError("set: expected a mapping KEY: VALUE, got %r" % (mapping,))
    return ["%s=%s" % (k, toml_value(v)) for k, v in (mapping or {}).items()]


def run_entry(entry):
    """A study's run as configured, a scene file or {scene: FILE, set: {KEY: VALUE}} ->
    (scene, [KEY=VALUE, ...])"""
    if isinstance(entry, str):
        return entry, []
    if not isinstance(entry, dict) or not isinstance(entry.get("scene"), str) or set(entry) - {"scene", "set"}:
        raise StudyError("expected a scene file or {scene: FILE, set: {KEY: VALUE}}, got %r" % (entry,))
    return entry["scene"], overrides(entry.get("set"))


def set_args(sets):
    """[KEY=VALUE, ...] -> [--set, KEY=VALUE, ...]"""
    return [a for s in sets for a in ("--set", s)]


class Mdem:
    """The mdem binary and what `mdem check` says of scenes (memoised: a Snakefile asks often)."""

    def __init__(self, binary):
        if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
            raise StudyError("%s: no mdem binary there; build it with scripts/setup.sh "
                             "(or give --config mdem=PATH)" % binary)
        self.binary = binary
        self._checked = {}
        self._assembly = {}

    def check(self, scene, sets):
        """The effective scene as a dict; StudyError with mdem's message (it names the key)."""
        key = (scene, tuple(sets))
        if key not in self._checked:
            p = subprocess.run([self.binary, "check", scene] + set_args(sets), capture_output=True, text=True)
            if p.returncode != 0:
                msg = p.stderr.strip().removeprefix("mdem: error: ")
                raise StudyError(msg or "mdem check %s failed (exit %d)" % (scene, p.returncode))
            self._checked[key] = tomllib.loads(p.stdout)
            m = re.search(r"^# reference assembly: reference-([0-9a-f]+)\.state", p.stdout, re.M)
            self._assembly[key] = m.group(1) if m else None
        return copy.deepcopy(self._checked[key])

    def assembly(self, scene, sets):
        """The hash of the scene's reference assembly (its cache file's name), None without one."""
        self.check(scene, sets)
        return self._assembly[(scene, tuple(sets))]


def digest(obj):
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def without_threads(scene):
    """The effective scene less run.threads (results do not depend on it; --resume may change it)."""
    s = copy.deepcopy(scene)
    s.get("run", {}).pop("threads", None)
    return s


class Run:
    """One run folder: its scene and overrides, its effective scene and its assembly folder."""

    def __init__(self, folder, scene, sets, effective, assembly_key, assemblies):
        self.folder = folder
        self.scene = scene
        self.sets = list(sets)
        self.effective = effective
        self.digest = digest(without_threads(effective))
        self.assembly_key = assembly_key or "none-" + self.digest
        self.assembly = os.path.join(assemblies, self.assembly_key)

    def args(self):
        """The scene and --set arguments of `mdem run` / `mdem prepare`."""
        return [self.scene] + set_args(self.sets)


class Registry:
    """Every run folder and assembly folder of the studies loaded so far."""

    def __init__(self, mdem, cache, assemblies):
        self.mdem = mdem
        self.cache = cache
        self.assemblies = assemblies
        self.runs = {}        # folder -> Run
        self.prepare = {}     # assembly folder -> the Run whose scene and overrides prepare it

    def add(self, folder, scene, sets):
        """Register a run (validated with mdem check); sets: [KEY=VALUE] without run.cache."""
        if not os.path.isfile(scene):
            raise StudyError("%s: no such scene file" % scene)
        sets = list(sets) + ["run.cache=%s" % json.dumps(self.cache)]
        run = Run(folder, scene, sets, self.mdem.check(scene, sets), self.mdem.assembly(scene, sets), self.assemblies)
        old = self.runs.get(folder)
        if old is not None and old.digest != run.digest:
            raise StudyError("%s: two studies make this run folder with different scenes" % folder)
        self.runs[folder] = run
        self.prepare.setdefault(run.assembly, run)
        return run


# ------------------------------------------------------------------------------------------------
# sweeps

def point_name(values):
    """The folder name of a grid point: KEY=VALUE,... with file-name-safe values."""
    return ",".join("%s=%s" % (k, re.sub(r"[^A-Za-z0-9._+-]", "_", toml_value(v).strip('"')))
                    for k, v in values)


def load_sweep(path, mdem):
    """A sweep config (YAML) -> (name, base scene, fixed sets, [(point values, sets)], chart).
    Refuses (StudyError naming the key) unknown keys, wrong types and bad values (each key and
    value checked by `mdem check --set` on the base scene with the fixed overrides), empty lists,
    a chart of a key that is not swept."""
    import yaml

    where = "sweep %s" % path
    if not os.path.isfile(path):
        raise StudyError("%s: no such file" % where)
    with open(path) as f:
        try:
            cfg = yaml.safe_load(f)
        except yaml.YAMLError as e:
            raise StudyError("%s: not YAML: %s" % (where, e))
    if not isinstance(cfg, dict):
        raise StudyError("%s: expected a mapping (name, scene, set, grid, seeds, chart)" % where)
    allowed = {"name", "scene", "set", "grid", "seeds", "chart"}
    for k in cfg:
        if k not in allowed:
            raise StudyError("%s: unknown entry '%s' (expected %s)" % (where, k, ", ".join(sorted(allowed))))
    name = str(cfg.get("name") or os.path.splitext(os.path.basename(path))[0])
    if not re.fullmatch(r"[A-Za-z0-9._-]+", name):
        raise StudyError("%s: name '%s': use letters, digits, '.', '_', '-'" % (where, name))
    scene = cfg.get("scene")
    if not isinstance(scene, str) or not scene:
        raise StudyError("%s: scene: give the base scene file (e.g. scenes/small_biaxial.toml)" % where)
    if not os.path.isfile(scene):
        raise StudyError("%s: scene: %s: no such file" % (where, scene))

    fixed = cfg.get("set") or {}
    try:
        fixed_sets = overrides(fixed)
        mdem.check(scene, fixed_sets)
    except StudyError as e:
        raise StudyError("%s: set: %s" % (where, e))

    grid = cfg.get("grid") or {}
    if not isinstance(grid, dict):
        raise StudyError("%s: grid: expected a mapping KEY: [VALUE, ...]" % where)
    grid = dict(grid)
    if "seeds" in cfg:
        if SEED_KEY in grid:
            raise StudyError("%s: seeds and grid.%s both given: give one" % (where, SEED_KEY))
        grid[SEED_KEY] = cfg["seeds"]
    if not grid:
        raise StudyError("%s: grid: no swept key (give KEY: [VALUE, ...] or seeds)" % where)
    for k, values in grid.items():
        label = "seeds" if k == SEED_KEY and "seeds" in cfg else "grid.%s" % k
        if k in fixed:
            raise StudyError("%s: %s is both swept and in set" % (where, label))
        if not isinstance(values, list):
            raise StudyError("%s: %s: expected a list of values, got %r" % (where, label, values))
        if not values:
            raise StudyError("%s: %s: empty list (give at least one value)" % (where, label))
        if len({toml_value(v) for v in values}) != len(values):
            raise StudyError("%s: %s: a value is given twice" % (where, label))
        for v in values:
            try:
                mdem.check(scene, fixed_sets + ["%s=%s" % (k, toml_value(v))])
            except StudyError as e:
                raise StudyError("%s: %s: value %s: %s" % (where, label, json.dumps(v), e))

    chart = cfg.get("chart") or {}
    if not isinstance(chart, dict) or set(chart) - {"measure", "against"}:
        raise StudyError("%s: chart: expected {measure: SUMMARY_KEY, against: SWEPT_KEY}" % where)
    chart = {"measure": chart.get("measure", "peak_stress_ratio"), "against": chart.get("against", next(iter(grid)))}
    if chart["against"] not in grid:
        raise StudyError("%s: chart.against: %s is not a swept key (swept: %s)"
                         % (where, chart["against"], ", ".join(grid)))

    keys = list(grid)
    points = []
    names = {}
    for combo in itertools.product(*(grid[k] for k in keys)):
        values = list(zip(keys, combo))
        pname = point_name(values)
        if pname in names:
            raise StudyError("%s: points %s and %s get the same folder name %s"
                             % (where, names[pname], values, pname))
        names[pname] = values
        points.append((pname, fixed_sets + ["%s=%s" % (k, toml_value(v)) for k, v in values]))
    return {"name": name, "scene": scene, "keys": keys, "points": points, "chart": chart}
