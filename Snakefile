# passivewalk study pipeline: seed gait -> spine -> grid columns -> Parquet dataset;
# basins, figures and an animation of the gaits -> results/report.html.
#
#   snakemake --cores 2                      # the default study (config/config.yaml)
#   snakemake --cores 2 --config configfile=my.yaml   # another config file
#   snakemake --cores 2 --directory .test    # the CI study (.test/config/config.yaml)
#
# See docs/workflow.md for the layout, the config and the dataset's columns.

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

from passivewalk.study.configio import ConfigFileError, merge_config

min_version("9.0")

# The config is read with yaml.safe_load (passivewalk.configio), not with
# Snakemake's configfile loader (YTE templating could run code): the file is
# config/config.yaml, or `--config configfile=PATH`.
try:
    CONFIG_FILE = merge_config(config)
except ConfigFileError as exc:
    raise WorkflowError(str(exc)) from None

validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/basin.smk"
include: "workflow/rules/gait.smk"


rule all:
    input:
        P.all_outputs(PLAN, REPORT_INPUTS),
    default_target: True
