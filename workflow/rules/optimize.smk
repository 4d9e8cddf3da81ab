# Gait optimisations (the config's `optimize:` section): one job per start
# (CMA-ES, at most max_evals evaluations: reproducible), then one job that
# polishes the best feasible record and verifies it, then the figures.
# Layout: passivewalk.study.paths (OPT_*); input functions in common.smk.

wildcard_constraints:
    opt="[A-Za-z][A-Za-z0-9_-]*",
    start=r"\d+",


rule optimize_start:
    input:
        warm=P.WARM,
    output:
        P.OPT_START,
    params:
        spec=optimize_spec,
        start=optimize_start_index,
        code=code("optimize_start"),
    log:
        P.log("optimize_start"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule optimize_finish:
    input:
        warm=P.WARM,
        starts=optimize_starts,
    output:
        history=P.OPT_HISTORY,
        optimum=P.OPT_OPTIMUM,
    params:
        spec=optimize_spec,
        code=code("optimize_finish"),
    log:
        P.log("optimize_finish"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule optimize_figures:
    input:
        history=P.OPT_HISTORY,
        optimum=P.OPT_OPTIMUM,
    output:
        [f for k in P.OPT_FIGURES
         for f in (report(P.opt_figure("{opt}", k), caption=f"../report/{k}.rst",
                          category="Optimisation",
                          labels={"figure": k, "optimisation": "{opt}"}),
                   P.opt_figure("{opt}", k, "svg"))],
        report(P.opt_figure("{opt}", P.OPT_ANIMATION, "gif"), caption="../report/opt_walker.rst",
               category="Optimisation",
               labels={"figure": "animation", "optimisation": "{opt}"}),
    params:
        spec=optimize_spec,
        code=code("optimize_figures"),
    log:
        P.log("optimize_figures"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT
