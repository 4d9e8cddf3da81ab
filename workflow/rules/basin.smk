# Basin slices of a study's seed gait (passivewalk.basin) and their figures.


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


rule basin_figure:
    input:
        "results/basins/{basin}.parquet",
    output:
        "results/figures/{basin}_basin.png",
    log:
        "logs/basins/{basin}_figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/basin_figure.py"
