# Branches along one parameter (passivewalk.jobs.branch: points and located events,
# their figures) and boundary curves across grid studies' boxes (drawn over the
# stability maps: report.smk's stability_map takes them as input).

BRANCHES, BOUNDARIES = PLAN.branches, PLAN.boundaries


wildcard_constraints:
    branch="[A-Za-z][A-Za-z0-9_-]*",
    boundary="[A-Za-z][A-Za-z0-9_-]*",


def branch_spec(wildcards):
    return BRANCHES[wildcards.branch].to_dict()


def boundary_spec(wildcards):
    b = BOUNDARIES[wildcards.boundary]
    if b.study != wildcards.study:
        raise WorkflowError(f"boundary {b.name} belongs to study {b.study}, not {wildcards.study}")
    return b.to_dict()


def boundary_study_spec(wildcards):
    return STUDIES[BOUNDARIES[wildcards.boundary].study].to_dict()


def study_boundaries(wildcards):
    """The boundary curves drawn on a study's stability map."""
    return [P.BOUNDARY.format(study=wildcards.study, boundary=n)
            for n in PLAN.boundaries_of(wildcards.study)]


rule branch:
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
