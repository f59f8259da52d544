"""Parameter sweeps and the studies built on them (``drillsim sweep``,
``drillsim critical-speed``, ``drillsim bifurcation``).

* :mod:`.spec` - sweep files: the base scenario, the axes, the points, and the
  checks the studies' parsers share
* :mod:`.store` - the CSV of a study and its manifest, resumed on a re-run
* :mod:`.executor` - where the points run (this process or Dask), with a progress bar
* :mod:`.worker` - what a worker does with one point: run the FMU, fast
* :mod:`.sweep` - the plain sweep: the stick-slip indices of every point
* :mod:`.critical_speed` - the critical drive speed of every point
* :mod:`.bifurcation` - the peaks of an output along one axis
* :mod:`.cli` - the three commands of ``drillsim``

The modules are imported on use (the plotting studies pull in matplotlib).
"""
