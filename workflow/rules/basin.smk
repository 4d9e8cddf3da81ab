# Basins of attraction of studies' seed gaits (passivewalk.jobs.basin): slices, radii
# along random rays (one job per batch), their summary, and their figures.


rule basin_slice:
    input:
        warm=P.WARM,
        seed=basin_seed,
    output:
        P.BASIN,
    params:
        spec=basin_spec,
        study=basin_study_spec,
        code=code("basin_slice"),
    log:
        P.log("basin_slice"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule ray_batch:
    input:
        warm=P.WARM,
        seed=ray_seed,
    output:
        P.RAY_PART,
    params:
        spec=ray_spec,
        study=ray_study_spec,
        batch=ray_batch_index,
        code=code("ray_batch"),
    log:
        P.log("ray_batch"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule ray_aggregate:
    input:
        ray_parts,
    output:
        P.RAYS,
    params:
        spec=ray_spec,
        study=ray_study_spec,
        code=code("ray_aggregate"),
    log:
        P.log("ray_aggregate"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule basin_summary:
    input:
        slices=[P.BASIN.format(basin=b) for b in BASINS],
        rays=[P.RAYS.format(rays=r) for r in RAYS],
    output:
        P.BASIN_SUMMARY,
    params:
        code=code("basin_summary"),
    log:
        P.log("basin_summary"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule basin_figure:
    input:
        P.BASIN,
    output:
        figure_outputs("{basin}", "basin", "../report/basin_slice.rst", "Basins of attraction",
                       {"figure": "basin slice", "name": "{basin}"}),
    params:
        code=code("basin_figure"),
    log:
        P.log("basin_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT


rule ray_figure:
    input:
        P.RAYS,
    output:
        figure_outputs("{rays}", "rays", "../report/rays.rst", "Basins of attraction",
                       {"figure": "basin radii", "name": "{rays}"}),
    params:
        code=code("ray_figure"),
    log:
        P.log("ray_figure"),
    threads: 1
    conda:
        "../envs/passivewalk.yaml"
    script:
        JOB_SCRIPT
