# passivewalk study pipeline: seed gait -> spine -> grid columns -> Parquet dataset.
#
#   snakemake --cores 2                      # the default study (config/config.yaml)
#   snakemake --cores 2 --directory .test    # the CI study (.test/config/config.yaml)
#
# See docs/workflow.md for the layout, the config and the dataset's columns.

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/basin.smk"


rule all:
    input:
        all_outputs(),
    default_target: True
