# Local run: snakemake --workflow-profile workflow/profiles/default
# (the workflow needs no profile; these are conveniences.  With the top-level
# Snakefile, Snakemake does not pick this directory up by itself.)
cores: 2
keep-going: true            # a failing job does not stop independent ones
rerun-incomplete: true      # outputs are written atomically; this only covers
                            # the case of a kill between rename and bookkeeping
show-failed-logs: true
printshellcmds: true
