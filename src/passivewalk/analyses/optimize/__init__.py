"""Gait optimisation: the most stable walker over chosen free parameters.

Modules: ``space`` (free parameters, boxes, the inertia parameterisation),
``objective`` (one candidate: warm-started gait, constraints, a record),
``search`` (IPOP-CMA-ES per start, polish), ``verify`` (the optimum re-checked),
``run`` (the whole optimisation, as the CLI runs it).
"""
