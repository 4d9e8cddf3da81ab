# Software of every rule, for `snakemake --software-deployment-method conda`.
# The supported way to run the workflow is the README's installation
# (`pip install -e ".[test]"` in the environment that runs snakemake); this
# file documents the same dependencies for conda deployments (untested here:
# the build machine has no conda).  The pip line installs this repository;
# conda resolves it relative to this file (workflow/envs -> repository root).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python >=3.11
  - numpy >=1.26,<3
  - scipy >=1.11,<2
  - numba >=0.68.1,<0.69
  - llvmlite >=0.50,<0.51
  - pandas >=2.1,<4
  - pyarrow >=15,<30
  - joblib >=1.3,<2
  - matplotlib-base >=3.8,<4
  - pyyaml >=6,<7
  - pip
  - pip:
      - -e ../..
