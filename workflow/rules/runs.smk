# The two rules every study's runs go through: `mdem prepare` once per reference assembly, and
# `mdem run` (or `mdem run --resume`) once per run folder. A study registers its runs in
# REGISTRY (mdemflow.Registry) when one of its targets is asked for.
#
# The target of a run folder RUN is RUN.done, which Snakemake touches when the job ends well
# (and of an assembly folder, KEY.done). Not summary.json: a job's outputs stay marked
# incomplete until Snakemake has noted its end, so a study stopped (Ctrl-C) just as a run
# ended would find a complete run's summary.json "incomplete", and --rerun-incomplete would
# delete it and run it again. A missing RUN.done only asks run_mdem.py again, which sees the
# complete run (summary.json) and runs nothing.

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


def done(runs):
    """The targets of runs: RUN.done for each (the run folder RUN is then complete)."""
    return [r.folder + ".done" for r in runs]


# The reference assembly of a group of runs: mdem prepare into ASSEMBLIES/KEY and the shared
# cache, with the scene and overrides of the group's first run (every run of the group has the
# same assembly-shaping values: KEY is their digest). A run block, not params: which run comes
# first may change (a sweep grows) without rerunning the preparation, and so every run after it.
# Resumable as a run is: run_mdem.py --prepare goes on from the folder's checkpoint (mdem prepare
# --resume), sees a complete preparation, or starts it (afresh with --force).
rule prepare:
    output: touch(ASSEMBLIES + "/{key}.done")
    log: ASSEMBLIES + "/{key}.log"
    wildcard_constraints: key="[0-9a-f]{16}"
    threads: config["threads"]["prepare"]
    run:
        args = shlex.join(prepare_of(ASSEMBLIES + "/" + wildcards.key).args()).replace("{", "{{").replace("}", "}}")
        shell("{PY} {SCRIPTS}/run_mdem.py --prepare --mdem {config[mdem]} --out {ASSEMBLIES}/{wildcards.key}"
              " --threads {threads} --log {log} -- " + args)


# One run: run_mdem.py starts it, continues it from its checkpoint (mdem run --resume), starts
# it afresh or sees it complete, as the folder says, and becomes mdem. params.scene is the
# digest of its effective scene: a changed scene value reruns exactly the runs it changes. The
# assembly is an ancient() input: its folder name is the digest of the values that shape it,
# so a prepare job that ran again (same values) does not make its runs look out of date. The
# job's log, RUN.log, begins "run_mdem: TIME: MODE: why" (MODE fresh, resume, force or done);
# Snakemake starts it anew for each attempt, RUN/log.txt (mdem's) keeps the whole run.
rule run:
    input: lambda w: ancient(run_of(w.run).assembly + ".done")
    output: touch("{run}.done")
    wildcard_constraints: run="(?!%s/).+" % re.escape(ASSEMBLIES)  # ASSEMBLIES/KEY.done: rule prepare
    log: "{run}.log"
    params:
        scene=lambda w: run_of(w.run).digest,
        args=lambda w: shlex.join(run_of(w.run).args()),
    threads: config["threads"]["run"]
    shell:
        "{PY} {SCRIPTS}/run_mdem.py --mdem {config[mdem]} --out {wildcards.run} --threads {threads}"
        " --log {log} -- {params.args}"
