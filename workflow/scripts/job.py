"""The one script of every rule: run the rule's job (passivewalk.jobs.registry),
then end the process without Python's teardown (passivewalk.jobs._job.exit_process)."""

from passivewalk.jobs._job import exit_process
from passivewalk.jobs.registry import run_rule

run_rule(snakemake)  # noqa: F821 -- defined by Snakemake's script directive
exit_process()       # only reached when the job succeeded
