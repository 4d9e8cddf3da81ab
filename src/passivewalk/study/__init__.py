"""The study layer: config -> a validated plan, the fan-out, the rows and the dataset.

:mod:`~passivewalk.study.plan` (the whole config, parsed once),
:mod:`~passivewalk.study.config` (studies: seed, grid, solver settings),
:mod:`~passivewalk.study.specs` (basin slices, ray sets, gait figures),
:mod:`~passivewalk.study.fanout` (seed, spine, columns along branches),
:mod:`~passivewalk.study.rows` (the record builder), :mod:`~passivewalk.study.probes`
(basin, ray and decay adapters), :mod:`~passivewalk.study.dataset` (Parquet
format), :mod:`~passivewalk.study.paths` (the output layout),
:mod:`~passivewalk.study.configio` (reading config files).  This ``__init__``
imports nothing, so a job's code fingerprint covers only the modules it imports.
"""
