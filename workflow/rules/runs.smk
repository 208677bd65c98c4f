# The two rules every study's runs go through: `mdem prepare` once per reference assembly, and
# `mdem run` (or `mdem run --resume`) once per run folder. A study registers its runs in
# REGISTRY (mdemflow.Registry) when one of its targets is asked for; a run folder's summary.json
# is its target (mdem writes it last, atomically: it is there only when the run is complete).

_LOADERS = []  # the studies' loaders, in order (each registers its runs once)


def study_loader(load):
    """Decorator: a study's loader, called once; a StudyError ends Snakemake with its message."""
    done = []

    def once():
        if not done:
            try:
                done.append(load())
            except mdemflow.StudyError as e:
                _fail(e)
        return done[0]

    _LOADERS.append(once)
    return once


def run_of(folder):
    """The registered run of a folder (loading the studies that are configured if need be)."""
    if folder not in REGISTRY.runs:
        for load in _LOADERS:
            load()
    if folder not in REGISTRY.runs:
        _fail("%s: not a run folder of any study (paper, accuracy, sweep)" % folder)
    return REGISTRY.runs[folder]


def prepare_of(folder):
    if folder not in REGISTRY.prepare:
        for load in _LOADERS:
            load()
    if folder not in REGISTRY.prepare:
        _fail("%s: not the reference-assembly folder of any run" % folder)
    return REGISTRY.prepare[folder]


def summaries(runs):
    return [r.folder + "/summary.json" for r in runs]


# The reference assembly of a group of runs: mdem prepare into ASSEMBLIES/KEY and the shared
# cache, with the scene and overrides of the group's first run (every run of the group has the
# same assembly-shaping values: KEY is their digest). A run block, not params: which run comes
# first may change (a sweep grows) without rerunning the preparation, and so every run after it.
# Not resumable (mdem does not checkpoint the preparation): a stopped one is prepared again.
rule prepare:
    output: ASSEMBLIES + "/{key}/reference.json"
    log: ASSEMBLIES + "/{key}.log"
    wildcard_constraints: key="[0-9a-f]{16}"
    threads: config["threads"]["prepare"]
    run:
        args = shlex.join(prepare_of(ASSEMBLIES + "/" + wildcards.key).args()).replace("{", "{{").replace("}", "}}")
        shell("{config[mdem]} prepare " + args + " --out {ASSEMBLIES}/{wildcards.key} --threads {threads}"
              " --force --quiet > {log} 2>&1")


# One run: run_mdem.py starts it, continues it from its checkpoint (mdem run --resume) or starts
# it afresh, as the folder says, and becomes mdem. params.scene is the digest of its effective
# scene: a changed scene value reruns exactly the runs it changes. The log, FOLDER.log, keeps
# every attempt (each begins with a "run_mdem:" line saying resume, fresh or force, and why).
rule run:
    input: lambda w: run_of(w.run).assembly + "/reference.json"
    output: "{run}/summary.json"
    log: "{run}.log"
    params:
        scene=lambda w: run_of(w.run).digest,
        args=lambda w: shlex.join(run_of(w.run).args()),
    threads: config["threads"]["run"]
    shell:
        "{PY} {SCRIPTS}/run_mdem.py --mdem {config[mdem]} --out {wildcards.run} --threads {threads}"
        " --log {log} -- {params.args}"
