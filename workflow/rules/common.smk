# Shared definitions: the parsed studies and the input functions of the rules.

from snakemake.exceptions import WorkflowError

from passivewalk import study as pw_study

try:
    STUDIES = pw_study.load_studies(config)
    REPRODUCE = pw_study.reproduce_studies(config, STUDIES)
    BASINS = pw_study.load_basins(config, STUDIES)
except pw_study.StudyConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

FIGURES = bool(config.get("figures", True))

# Version + hash of the solver's sources: a change reruns the cache-warming
# rule, and with it every job that depends on it.
CODE_FINGERPRINT = pw_study.code_fingerprint()

WARM = "results/warm-cache.json"


wildcard_constraints:
    study="[A-Za-z][A-Za-z0-9_-]*",
    basin="[A-Za-z][A-Za-z0-9_-]*",
    col=r"\d+",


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


def all_outputs():
    out = expand("results/studies/{study}.parquet", study=STUDIES)
    if FIGURES:
        out += expand(
            "results/figures/{study}_stability.png",
            study=[n for n, s in STUDIES.items() if s.has_grid],
        )
    out += expand("results/reproduction/{study}.csv", study=REPRODUCE)
    out += expand("results/basins/{basin}.parquet", basin=BASINS)
    if FIGURES:
        out += expand("results/figures/{basin}_basin.png", basin=BASINS)
    return out
