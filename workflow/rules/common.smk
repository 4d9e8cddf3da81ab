# Shared definitions: the parsed studies and the input functions of the rules.

import os

from snakemake.exceptions import WorkflowError

from passivewalk import configio as pw_configio
from passivewalk import report as pw_report
from passivewalk import study as pw_study

try:
    STUDIES = pw_study.load_studies(config)
    REPRODUCE = pw_study.reproduce_studies(config, STUDIES)
    BASINS = pw_study.load_basins(config, STUDIES)
    RAYS = pw_study.load_rays(config, STUDIES)
    GAITS = pw_study.load_gaits(config, STUDIES)
except pw_study.StudyConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

FIGURES = bool(config.get("figures", True))

# Version + hash of the solver's sources: a change reruns the cache-warming
# rule, and with it every job that depends on it.
CODE_FINGERPRINT = pw_study.code_fingerprint()

WARM = "results/warm-cache.json"


wildcard_constraints:
    study="[A-Za-z][A-Za-z0-9_-]*",
    # not the reserved name "summary" (results/basins/summary.parquet)
    basin="(?!summary(?![A-Za-z0-9_-]))[A-Za-z][A-Za-z0-9_-]*",
    rays="[A-Za-z][A-Za-z0-9_-]*",
    col=r"\d+",
    batch=r"\d+",


def study_spec(wildcards):
    """The study's canonical description (dict), passed to every job."""
    return STUDIES[wildcards.study].to_dict()


def column_source(wildcards):
    """A column job starts from the spine (the seed for a study without grid)."""
    s = STUDIES[wildcards.study]
    if int(wildcards.col) >= s.n_cols:
        raise WorkflowError(f"study {s.name}: col {wildcards.col} out of range 0..{s.n_cols - 1}")
    kind = "spine" if s.has_grid else "seed"
    return f"results/work/{wildcards.study}/{kind}.parquet"


def basin_spec(wildcards):
    return BASINS[wildcards.basin].to_dict()


def basin_study_spec(wildcards):
    return STUDIES[BASINS[wildcards.basin].study].to_dict()


def basin_seed(wildcards):
    return f"results/work/{BASINS[wildcards.basin].study}/seed.parquet"


def study_parts(wildcards):
    s = STUDIES[wildcards.study]
    return expand(
        "results/dataset/study={study}/col={col}/part-0.parquet",
        study=s.name,
        col=range(s.n_cols),
    )


def ray_spec(wildcards):
    return RAYS[wildcards.rays].to_dict()


def ray_study_spec(wildcards):
    return STUDIES[RAYS[wildcards.rays].study].to_dict()


def ray_seed(wildcards):
    return f"results/work/{RAYS[wildcards.rays].study}/seed.parquet"


def ray_batch_index(wildcards):
    r = RAYS[wildcards.rays]
    if int(wildcards.batch) >= r.n_batches:
        raise WorkflowError(f"rays {r.name}: batch {wildcards.batch} out of range "
                            f"0..{r.n_batches - 1}")
    return int(wildcards.batch)


def ray_parts(wildcards):
    return expand(
        "results/basins/rays/{rays}/batch={batch}/part-0.parquet",
        rays=wildcards.rays,
        batch=range(RAYS[wildcards.rays].n_batches),
    )


def gait_spec(wildcards):
    if wildcards.study not in GAITS:
        raise WorkflowError(f"no figures of study {wildcards.study!r}: it is not under gaits:")
    return GAITS[wildcards.study].to_dict()


GRID_STUDIES = [n for n, s in STUDIES.items() if s.has_grid]


def figure(name, kind, fmt="png"):
    return f"results/figures/{name}_{kind}.{fmt}"


def report_manifest():
    """What results/report.html shows, in order, and where each item comes from
    (passivewalk.report.build_report): paths relative to the working directory."""
    items = [
        {"kind": "reproduction", "name": s, "table": f"results/reproduction/{s}.csv",
         "files": [], "sources": [f"results/studies/{s}.parquet"]}
        for s in REPRODUCE
    ]
    items += [
        {"kind": "stability_map", "name": s, "image": figure(s, "stability"),
         "files": [figure(s, "stability", "svg")], "sources": [f"results/studies/{s}.parquet"]}
        for s in GRID_STUDIES
    ]
    for g in GAITS:
        seed = f"results/work/{g}/seed.parquet"
        for kind in ("gait", "eigenvalues", "decay"):
            items.append({"kind": kind, "name": g, "image": figure(g, kind),
                          "files": [figure(g, kind, "svg")],
                          "sources": [f"results/gaits/{g}_decay.parquet" if kind == "decay"
                                      else seed]})
        items.append({"kind": "animation", "name": g, "image": figure(g, "walker", "gif"),
                      "files": [], "sources": [seed]})
    summary = "results/basins/summary.parquet"
    if BASINS or RAYS:
        items.append({"kind": "basin_summary", "name": "summary", "table": summary,
                      "files": [], "sources": []})
    items += [
        {"kind": "basin_slice", "name": b, "image": figure(b, "basin"),
         "files": [figure(b, "basin", "svg")],
         "sources": [f"results/basins/{b}.parquet", summary]}
        for b in BASINS
    ]
    items += [
        {"kind": "rays", "name": r, "image": figure(r, "rays"), "files": [figure(r, "rays", "svg")],
         "sources": [f"results/basins/rays/{r}.parquet", summary]}
        for r in RAYS
    ]
    snakefile = os.path.relpath(workflow.main_snakefile)
    command = "snakemake --cores 2"
    if snakefile != "Snakefile":
        command = f"snakemake --snakefile {os.path.abspath(snakefile)} --cores 2"
    if CONFIG_FILE != pw_configio.DEFAULT_CONFIG:
        command += f" --config configfile={CONFIG_FILE}"
    return {
        "command": command,
        "config_file": pw_report.config_source(config, CONFIG_FILE),
        "config": config,
        "items": items,
    }


REPORT_MANIFEST = report_manifest()
# Every file the report shows or cites (its inputs), once each, in order.
REPORT_INPUTS = list(
    dict.fromkeys(
        p
        for it in REPORT_MANIFEST["items"]
        for p in [it.get("image"), it.get("table"), *it["files"], *it["sources"]]
        if p
    )
)


def all_outputs():
    out = expand("results/studies/{study}.parquet", study=STUDIES)
    out += expand("results/reproduction/{study}.csv", study=REPRODUCE)
    out += expand("results/basins/{basin}.parquet", basin=BASINS)
    out += expand("results/basins/rays/{rays}.parquet", rays=RAYS)
    if BASINS or RAYS:
        out.append("results/basins/summary.parquet")
    out += expand("results/gaits/{study}_decay.parquet", study=GAITS)
    if FIGURES:
        out += REPORT_INPUTS
        out.append("results/report.html")
    return out
