# snakemake paper: the paper's three biaxial tests (alpha = 0, 1, 5) from one reference assembly
# (one prepare job), every figure of viz/scripts/figures.py into FIGURES, and compare_runs.py's
# table of the paper's findings into RUNS/paper_table.md (and .json).

PAPER = list(config["paper"])  # run names: RUNS/NAME
PAPER_FIGURES = [FIGURES + "/fig6.png"] + [
    "%s/%s_%s" % (FIGURES, name, f) for name in PAPER
    for f in ("fig7.png", "fig8.png", "fig9.png", "fig11.png", "fig13.png", "fig14.png", "numbers.json")]


@study_loader
def paper_runs():
    runs = []
    for name, entry in config["paper"].items():
        try:
            scene, sets = mdemflow.run_entry(entry)
            runs.append(REGISTRY.add(os.path.join(RUNS, name), scene,
                                     mdemflow.overrides(config.get("paper_set")) + sets))
        except mdemflow.StudyError as e:
            raise mdemflow.StudyError("config paper.%s: %s" % (name, e))
    return runs


rule paper:
    input: PAPER_FIGURES, RUNS + "/paper_table.md"


rule paper_figures:
    input: lambda w: done(paper_runs())
    output: PAPER_FIGURES
    log: LOGS + "/paper_figures.log"
    params: runs=lambda w: " ".join(r.folder for r in paper_runs())
    shell: "{PY} {VIZ}/figures.py {params.runs} --out {FIGURES} > {log} 2>&1"


rule paper_table:
    input: lambda w: done(paper_runs())
    output: md=RUNS + "/paper_table.md", json=RUNS + "/paper_table.json"
    log: LOGS + "/paper_table.log"
    params: runs=lambda w: " ".join(r.folder for r in paper_runs())
    shell: "{PY} {VIZ}/compare_runs.py {params.runs} --json {output.json} > {output.md} 2> {log}"
