# Products of the aggregated studies (a stability map per grid study, the
# comparison of the reproduced gait with the published one) and the report:
# results/report.html (passivewalk.report), and the captions of
# `snakemake --report` (workflow/report/*.rst).


report: "../report/workflow.rst"


localrules:
    all,
    aggregate,
    stability_map,
    reproduction,
    basin_figure,
    ray_aggregate,
    basin_summary,
    ray_figure,
    eigenvalue_figure,
    decay_figure,
    report,


rule stability_map:
    input:
        "results/studies/{study}.parquet",
    output:
        report(
            "results/figures/{study}_stability.png",
            caption="../report/stability_map.rst",
            category="Stability maps",
            labels={"figure": "stability map", "study": "{study}"},
        ),
        "results/figures/{study}_stability.svg",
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
        report(
            "results/reproduction/{study}.csv",
            caption="../report/reproduction.rst",
            category="Reproduction",
            labels={"table": "paper vs ours", "study": "{study}"},
        ),
    params:
        spec=study_spec,
    log:
        "logs/{study}/reproduction.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/reproduction.py"


rule report:
    input:
        REPORT_INPUTS,
    output:
        "results/report.html",
    params:
        manifest=REPORT_MANIFEST,
    log:
        "logs/report.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/report.py"
