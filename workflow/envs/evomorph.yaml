# The software environment of every rule (`snakemake --sw-deployment-method conda`).
# Without --sw-deployment-method conda the rules use the current environment, in which
# evomorph must be installed (`pip install -e .`).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      # the evomorph package from this repository (path relative to this file)
      - -e ../..
