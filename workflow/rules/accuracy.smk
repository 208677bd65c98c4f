# snakemake accuracy: the speed-against-error study of docs/accuracy.md. The variants of
# config["accuracy"] (workflow/config/accuracy.yaml) into RUNS/sens/NAME, measured against the
# paper's run (RUNS/alpha5, made by the paper's rules if missing), then viz/scripts/accuracy.py's
# table (RUNS/sens/accuracy.md) and chart (FIGURES/accuracy_pareto.png), and compare_runs.py's
# table of the variants (RUNS/sens/table.md).
import yaml

with open(config["accuracy"]) as _f:
    ACCURACY = yaml.safe_load(_f)


@study_loader
def accuracy_runs():
    paper_runs()  # the reference and the alpha = 1 run are the paper's
    runs = {}
    for name, entry in ACCURACY["runs"].items():
        try:
            runs[name] = REGISTRY.add(os.path.join(RUNS, "sens", name), *mdemflow.run_entry(entry))
        except mdemflow.StudyError as e:
            raise mdemflow.StudyError("%s: runs.%s: %s" % (config["accuracy"], name, e))
    return runs


def accuracy_run(name):
    """A run of the study by name: a variant (NAME or sens/NAME) or a paper run (alpha5)."""
    accuracy_runs()
    return run_of(os.path.join(RUNS, "sens", name) if name in ACCURACY["runs"] else os.path.join(RUNS, name))


rule accuracy:
    input: FIGURES + "/accuracy_pareto.png", RUNS + "/sens/accuracy.md", RUNS + "/sens/table.md"


rule accuracy_chart:
    input: lambda w: done(list(accuracy_runs().values()) + [accuracy_run(ACCURACY["reference"])])
    output: png=FIGURES + "/accuracy_pareto.png", md=RUNS + "/sens/accuracy.md"
    log: LOGS + "/accuracy_chart.log"
    params:
        args=lambda w: shlex.join(
            ["--reference", accuracy_run(ACCURACY["reference"]).folder, "--seeds"]
            + [accuracy_run(s).folder for s in ACCURACY["seeds"]]
            + [a for label, name in ACCURACY["chart"].items()
               for a in ("--variant", "%s=%s" % (label, accuracy_run(name).folder))])
    shell: "{PY} {VIZ}/accuracy.py {params.args} --markdown {output.md} --png {output.png} > {log} 2>&1"


rule accuracy_table:
    input: lambda w: done(accuracy_run(p) for p in ACCURACY["table"])
    output: RUNS + "/sens/table.md"
    log: LOGS + "/accuracy_table.log"
    params: runs=lambda w: " ".join(accuracy_run(p).folder for p in ACCURACY["table"])
    shell: "{PY} {VIZ}/compare_runs.py {params.runs} > {output} 2> {log}"
