"""drillsim - Python harness for the Drillstring stick-slip FMU (FMI 2.0 Co-Simulation).

Public API (SI units, as in the FMU):

* :func:`drillsim.fmu.simulate` - run the FMU alone through FMPy
* :mod:`drillsim.components` - drive, controllers (stiff PI, SoftTorque,
  Z-Torque), mud models: one ``reset``/``step`` interface
* :func:`drillsim.master.simulate_system` - the FMU coupled with them
* :func:`drillsim.scenario.load_scenario`, :func:`drillsim.scenario.run_scenario`
* :func:`drillsim.indices.stick_slip_indices` - stuck fraction, severity, UTR, ...
* :func:`drillsim.modes.string_modes` - natural frequencies and mode shapes
* :func:`drillsim.results.write_csv`, :func:`drillsim.results.read_csv`
* :mod:`drillsim.plots` - time history, phase portrait, mode shapes
* :func:`drillsim.demo.run_demo`
"""

from .indices import stick_slip_indices

__version__ = "0.2.0"
__all__ = ["stick_slip_indices", "__version__"]
