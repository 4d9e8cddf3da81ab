# Figures of studies' seed gaits (the studies under `gaits:`): the paper's
# Fig. 2, the eigenvalues, the decay of perturbations and an animation.


rule gait_figure:
    input:
        warm=WARM,
        seed="results/work/{study}/seed.parquet",
    output:
        report(
            "results/figures/{study}_gait.png",
            caption="../report/gait.rst",
            category="Gait",
            labels={"figure": "Fig. 2", "study": "{study}"},
        ),
        "results/figures/{study}_gait.svg",
    params:
        spec=study_spec,
        gait=gait_spec,
    log:
        "logs/{study}/gait_figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/gait_figure.py"


rule eigenvalue_figure:
    input:
        seed="results/work/{study}/seed.parquet",
    output:
        report(
            "results/figures/{study}_eigenvalues.png",
            caption="../report/eigenvalues.rst",
            category="Gait",
            labels={"figure": "eigenvalues", "study": "{study}"},
        ),
        "results/figures/{study}_eigenvalues.svg",
    params:
        spec=study_spec,
    log:
        "logs/{study}/eigenvalue_figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/eigenvalue_figure.py"


rule decay:
    input:
        warm=WARM,
        seed="results/work/{study}/seed.parquet",
    output:
        "results/gaits/{study}_decay.parquet",
    params:
        spec=study_spec,
        gait=gait_spec,
    log:
        "logs/{study}/decay.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/decay.py"


rule decay_figure:
    input:
        "results/gaits/{study}_decay.parquet",
    output:
        report(
            "results/figures/{study}_decay.png",
            caption="../report/decay.rst",
            category="Gait",
            labels={"figure": "decay of perturbations", "study": "{study}"},
        ),
        "results/figures/{study}_decay.svg",
    log:
        "logs/{study}/decay_figure.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/decay_figure.py"


rule animation:
    input:
        warm=WARM,
        seed="results/work/{study}/seed.parquet",
    output:
        report(
            "results/figures/{study}_walker.gif",
            caption="../report/animation.rst",
            category="Gait",
            labels={"figure": "animation", "study": "{study}"},
        ),
    params:
        spec=study_spec,
        gait=gait_spec,
    log:
        "logs/{study}/animation.log",
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        "../scripts/animation.py"
