# The fan-out: warm cache -> seed -> spine -> one job per grid column -> aggregate.


rule warm_cache:
    output:
        WARM,
    params:
        code=CODE_FINGERPRINT,
    log:
        "logs/warm_cache.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/warm_cache.py"


rule seed:
    input:
        warm=WARM,
    output:
        "results/work/{study}/seed.parquet",
    params:
        spec=study_spec,
    log:
        "logs/{study}/seed.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/seed.py"


rule spine:
    input:
        warm=WARM,
        seed="results/work/{study}/seed.parquet",
    output:
        "results/work/{study}/spine.parquet",
    params:
        spec=study_spec,
    log:
        "logs/{study}/spine.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/spine.py"


rule column:
    input:
        warm=WARM,
        source=column_source,
    output:
        "results/dataset/study={study}/col={col}/part-0.parquet",
    params:
        spec=study_spec,
        col=lambda wildcards: int(wildcards.col),
    log:
        "logs/{study}/col={col}.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/column.py"


rule aggregate:
    input:
        study_parts,
    output:
        "results/studies/{study}.parquet",
    params:
        spec=study_spec,
    log:
        "logs/{study}/aggregate.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/aggregate.py"
