# The benchmark's cells (`pipescan benchmark` writes the config and runs this file; see
# benchmark/README.md): per track, the improved set-up's view database and calibration once,
# then one closed loop per structure sharing them. Every rule calls the pipescan command and
# nothing else, so a cell's bytes do not depend on the executor or the order jobs ran in.
#
#   snakemake -s workflow/benchmark.smk --configfile DIR/config.json --directory DIR \
#     --profile workflow/profiles/local --cores 2

import shlex

PIPESCAN = config["pipescan"]
TRACKS = config["tracks"]
CELLS = config["cells"]
SCANS = int(config.get("scans", 0))
# --classifier-cmd options (quoted): calibrated per track and run in every cell.
CLASSIFIERS = config.get("classifier_options", "")


def environment(track):
    t = TRACKS[track]
    out = []
    if t["profile"]:
        out += ["--profile", t["profile"]]
    if t["water"]:
        out += ["--water", t["water"]]
    return " ".join(shlex.quote(o) for o in out)


wildcard_constraints:
    track=r"[a-z0-9-]+",
    structure=r"[a-z0-9-]+",


localrules: all


rule all:
    input:
        [f"cells/{name}/metrics.json" for name in CELLS],


rule calibration:
    output:
        "calibration/{track}/calibration.json",
    log:
        "logs/calibration/{track}.log",
    benchmark:
        "logs/times/calibration-{track}.tsv"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=120,
    params:
        env=lambda w: environment(w.track),
        seed=config["seed"],
        structures=config["calibration_structures"],
        scans=config["calibration_scans"],
    shell:
        "{PIPESCAN:q} calibrate --out calibration/{wildcards.track} {params.env} "
        "--calibration-structures {params.structures} --calibration-scans {params.scans} "
        "--seed {params.seed} --threads {threads} {CLASSIFIERS} --quiet > {log:q} 2>&1"


rule cell:
    input:
        calibration="calibration/{track}/calibration.json",
        cell=lambda w: CELLS[f"{w.track}/{w.structure}"]["input"],
    output:
        "cells/{track}/{structure}/metrics.json",
    log:
        "logs/cells/{track}/{structure}.log",
    benchmark:
        "logs/times/cell-{track}-{structure}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=60,
    params:
        env=lambda w: environment(w.track),
        cell=lambda w: CELLS[f"{w.track}/{w.structure}"],
        scans=f"--scans {SCANS}" if SCANS > 0 else "",
    shell:
        "{PIPESCAN:q} closed-loop {params.cell[mission_args]} "
        "--db calibration/{wildcards.track}/views-scanner-crops "
        "--calibration calibration/{wildcards.track} {params.env} --seed {params.cell[seed]} "
        "{params.scans} --threads {threads} --out cells/{wildcards.track}/{wildcards.structure} "
        "--times logs/times/stages-{wildcards.track}-{wildcards.structure}.csv "
        "{CLASSIFIERS} --quiet > {log:q} 2>&1"
