# Figures of studies' seed gaits (the studies under `gaits:`): the paper's
# Fig. 2, the eigenvalues, the decay of perturbations and an animation.


rule gait_figure:
    input:
        warm=P.WARM,
        seed=P.SEED,
    output:
        figure_outputs("{study}", "gait", "../report/gait.rst", "Gait",
                       {"figure": "Fig. 2", "study": "{study}"}),
    params:
        spec=study_spec,
        gait=gait_spec,
        code=code("gait_figure"),
    log:
        P.log("gait_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule eigenvalue_figure:
    input:
        seed=P.SEED,
    output:
        figure_outputs("{study}", "eigenvalues", "../report/eigenvalues.rst", "Gait",
                       {"figure": "eigenvalues", "study": "{study}"}),
    params:
        spec=study_spec,
        code=code("eigenvalue_figure"),
    log:
        P.log("eigenvalue_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule decay:
    input:
        warm=P.WARM,
        seed=P.SEED,
    output:
        P.DECAY,
    params:
        spec=study_spec,
        gait=gait_spec,
        code=code("decay"),
    log:
        P.log("decay"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule decay_figure:
    input:
        P.DECAY,
    output:
        figure_outputs("{study}", "decay", "../report/decay.rst", "Gait",
                       {"figure": "decay of perturbations", "study": "{study}"}),
    params:
        code=code("decay_figure"),
    log:
        P.log("decay_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule animation:
    input:
        warm=P.WARM,
        seed=P.SEED,
    output:
        report(
            P.figure("{study}", "walker", "gif"),
            caption="../report/animation.rst",
            category="Gait",
            labels={"figure": "animation", "study": "{study}"},
        ),
    params:
        spec=study_spec,
        gait=gait_spec,
        code=code("animation"),
    log:
        P.log("animation"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT
