"""The jobs layer: the only code that knows files, logs and threads.

One module per job family (:mod:`~passivewalk.jobs.grid`, :mod:`~passivewalk.jobs.basin`,
:mod:`~passivewalk.jobs.decay`, :mod:`~passivewalk.jobs.figures`,
:mod:`~passivewalk.jobs.gait_figures`, :mod:`~passivewalk.jobs.report`); the rules
reach them through :mod:`passivewalk.jobs.registry`.  This ``__init__`` imports
nothing, so a job's code fingerprint covers only the modules it imports.
"""
