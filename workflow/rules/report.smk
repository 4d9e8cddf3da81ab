# Products of the aggregated studies: a stability map per grid study and the
# comparison of the reproduced gait with the published one.


localrules:
    all,
    aggregate,
    stability_map,
    reproduction,
    basin_figure,


rule stability_map:
    input:
        "results/studies/{study}.parquet",
    output:
        "results/figures/{study}_stability.png",
    params:
        spec=study_spec,
    log:
        "logs/{study}/stability_map.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/stability_map.py"


rule reproduction:
    input:
        "results/studies/{study}.parquet",
    output:
        "results/reproduction/{study}.csv",
    params:
        spec=study_spec,
    log:
        "logs/{study}/reproduction.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/reproduction.py"
