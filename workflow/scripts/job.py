"""The one script of every rule: run the rule's job (passivewalk.jobs.registry)."""

from passivewalk.jobs.registry import run_rule

run_rule(snakemake)  # noqa: F821 -- defined by Snakemake's script directive
