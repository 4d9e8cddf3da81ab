# Branches along one parameter (passivewalk.jobs.branch: points and located events,
# their figures) and boundary curves across grid studies' boxes (drawn over the
# stability maps: report.smk's stability_map takes them as input).

wildcard_constraints:
    branch="[A-Za-z][A-Za-z0-9_-]*",
    boundary="[A-Za-z][A-Za-z0-9_-]*",


rule branch:
    input:
        warm=P.WARM,
    output:
        points=P.BRANCH_POINTS,
        events=P.BRANCH_EVENTS,
    params:
        spec=branch_spec,
        code=code("branch"),
    log:
        P.log("branch"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule boundary:
    input:
        warm=P.WARM,
    output:
        P.BOUNDARY,
    params:
        spec=boundary_spec,
        study=boundary_study_spec,
        code=code("boundary"),
    log:
        P.log("boundary"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule branch_figure:
    input:
        points=P.BRANCH_POINTS,
        events=P.BRANCH_EVENTS,
    output:
        figure_outputs("{branch}", "bifurcation", "../report/bifurcation.rst", "Branches",
                       {"figure": "bifurcation diagram", "branch": "{branch}"}),
        figure_outputs("{branch}", "eigenpath", "../report/eigenpath.rst", "Branches",
                       {"figure": "eigenvalue path", "branch": "{branch}"}),
    params:
        code=code("branch_figure"),
    log:
        P.log("branch_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT
