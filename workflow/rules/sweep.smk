# snakemake sweep --config sweep=FILE: one run per point of the grid in FILE (a base scene, fixed
# overrides, swept keys -> lists of values, seeds; workflow/config/sweep.yaml shows one) into
# RUNS/sweeps/NAME/KEY=VALUE,.../, then RUNS/sweeps/NAME/summary.csv (every run's summary.json,
# the swept keys as columns) and RUNS/sweeps/NAME/MEASURE_vs_KEY.png. The whole grid is checked
# (mdem check --set for each key and value, then each point) before any job starts.


@study_loader
def sweep_study():
    """The configured sweep (None when --config sweep=FILE was not given)."""
    path = config.get("sweep") or ""
    if not path:
        return None
    s = mdemflow.load_sweep(path, MDEM)
    s["folder"] = os.path.join(RUNS, "sweeps", s["name"])
    s["runs"] = []
    for pname, sets in s["points"]:
        try:
            s["runs"].append(REGISTRY.add(os.path.join(s["folder"], pname), s["scene"], sets))
        except mdemflow.StudyError as e:
            raise mdemflow.StudyError("sweep %s: point %s: %s" % (path, pname, e))
    return s


def the_sweep(name=None):
    s = sweep_study()
    if s is None:
        _fail("sweep: no grid given: snakemake sweep --config sweep=FILE (e.g. workflow/config/sweep.yaml)")
    if name is not None and name != s["name"]:
        _fail("sweep %s: the configured sweep is %s (--config sweep=FILE)" % (name, s["name"]))
    return s


def sweep_chart(s):
    return "%s/%s_vs_%s.png" % (s["folder"], s["chart"]["measure"], s["chart"]["against"])


rule sweep:
    input: lambda w: [the_sweep()["folder"] + "/summary.csv", sweep_chart(the_sweep())]


rule sweep_table:
    input: lambda w: done(the_sweep(w.name)["runs"])
    output: RUNS + "/sweeps/{name}/summary.csv"
    log: RUNS + "/sweeps/{name}/summary.log"
    params:
        swept=lambda w: shlex.join(the_sweep(w.name)["keys"]),
        runs=lambda w: shlex.join(r.folder for r in the_sweep(w.name)["runs"]),
    shell: "{PY} {VIZ}/sweep.py table --out {output} --keys {params.swept} -- {params.runs} > {log} 2>&1"


rule sweep_chart:
    input: RUNS + "/sweeps/{name}/summary.csv"
    output: RUNS + "/sweeps/{name}/{measure}_vs_{against}.png"
    log: RUNS + "/sweeps/{name}/{measure}_vs_{against}.log"
    params: swept=lambda w: shlex.join(the_sweep(w.name)["keys"])
    shell:
        "{PY} {VIZ}/sweep.py chart {input} --measure {wildcards.measure} --against {wildcards.against}"
        " --keys {params.swept} --out {output} > {log} 2>&1"
