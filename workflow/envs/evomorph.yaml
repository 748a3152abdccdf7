# The software environment of every rule (`snakemake --sw-deployment-method conda`): the Python
# and the package versions of requirements.lock, which docs/performance.md's timings and the docs'
# figures were measured with. Without --sw-deployment-method conda the rules use the current
# environment, in which evomorph must be installed (the README's Quickstart).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11.7
  - pip
  - pip:
      # every package at its locked version (paths relative to this file)
      - -c ../../requirements.lock
      # the evomorph package from this repository
      - -e ../..
