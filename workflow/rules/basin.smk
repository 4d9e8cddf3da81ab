# Basins of attraction of studies' seed gaits (passivewalk.analyses.basin): slices, radii
# along random rays (one job per batch), their summary, and their figures.


rule basin_slice:
    input:
        warm=WARM,
        seed=basin_seed,
    output:
        "results/basins/{basin}.parquet",
    params:
        spec=basin_spec,
        study=basin_study_spec,
    log:
        "logs/basins/{basin}.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/basin_slice.py"


rule ray_batch:
    input:
        warm=WARM,
        seed=ray_seed,
    output:
        "results/basins/rays/{rays}/batch={batch}/part-0.parquet",
    params:
        spec=ray_spec,
        study=ray_study_spec,
        batch=ray_batch_index,
    log:
        "logs/basins/rays/{rays}/batch={batch}.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/ray_batch.py"


rule ray_aggregate:
    input:
        ray_parts,
    output:
        "results/basins/rays/{rays}.parquet",
    params:
        spec=ray_spec,
        study=ray_study_spec,
    log:
        "logs/basins/rays/{rays}/aggregate.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/ray_aggregate.py"


rule basin_summary:
    input:
        slices=expand("results/basins/{basin}.parquet", basin=BASINS),
        rays=expand("results/basins/rays/{rays}.parquet", rays=RAYS),
    output:
        "results/basins/summary.parquet",
    log:
        "logs/basins/summary.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/basin_summary.py"


rule basin_figure:
    input:
        "results/basins/{basin}.parquet",
    output:
        report(
            "results/figures/{basin}_basin.png",
            caption="../report/basin_slice.rst",
            category="Basins of attraction",
            labels={"figure": "basin slice", "name": "{basin}"},
        ),
        "results/figures/{basin}_basin.svg",
    log:
        "logs/basins/{basin}_figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/basin_figure.py"


rule ray_figure:
    input:
        "results/basins/rays/{rays}.parquet",
    output:
        report(
            "results/figures/{rays}_rays.png",
            caption="../report/rays.rst",
            category="Basins of attraction",
            labels={"figure": "basin radii", "name": "{rays}"},
        ),
        "results/figures/{rays}_rays.svg",
    log:
        "logs/basins/rays/{rays}/figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/ray_figure.py"
