"""How robust a gait is (issue 21).

Modules: ``linear`` (measures of the step-map Jacobian J alone: transient
growth, eigenvalue condition, ε-pseudospectral radius, gait sensitivity norm),
``pseudospectra`` (the criss-cross algorithm for the ε-pseudospectral radius),
``sensitivity`` (the walker's gait sensitivity norm for the floor-height
disturbance: B, C, D at the fixed point), ``measures`` (the deterministic
measures as flat values: the dataset's columns), ``tolerance`` (the build
tolerance: the worst max|λ| over relative parameter errors ≤ δ).
"""
