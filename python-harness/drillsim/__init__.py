"""drillsim - Python harness for the Drillstring stick-slip FMU (FMI 2.0 Co-Simulation).

Public API (SI units, as in the FMU):

* :func:`drillsim.fmu.simulate` - run the FMU through FMPy
* :func:`drillsim.indices.stick_slip_indices` - stuck fraction, severity, UTR, ...
* :func:`drillsim.results.write_csv`, :func:`drillsim.results.read_csv`
* :func:`drillsim.plots.plot_time_history`
* :func:`drillsim.demo.run_demo`
"""

from .indices import stick_slip_indices

__version__ = "0.1.0"
__all__ = ["stick_slip_indices", "__version__"]
