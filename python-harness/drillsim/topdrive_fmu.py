"""The TopDrive FMU (dist/TopDrive.fmu) as a component of the harness master.

TopDrive.fmu holds the same controller and drive equations as
:class:`drillsim.components.TopDrive`, in C, built from the project's generic FMI
layer.  :class:`FmuTopDrive` couples it FMU to FMU with the Drillstring FMU in
:func:`drillsim.master.simulate_system`; :func:`fmu_parameters` gives the
TopDrive FMU's parameter values of a Python TopDrive (used by the SSP writer).
"""

import os
from pathlib import Path

from .controllers import topdrive_fmu_values

__all__ = ["TOPDRIVE_ENV", "default_topdrive_path", "fmu_parameters", "FmuTopDrive"]

#: Environment variable that overrides the TopDrive FMU's location.
TOPDRIVE_ENV = "DRILLSIM_TOPDRIVE_FMU"


def default_topdrive_path():
    """``$DRILLSIM_TOPDRIVE_FMU``, else TopDrive.fmu next to the Drillstring FMU."""
    from .fmu import default_fmu_path

    env = os.environ.get(TOPDRIVE_ENV)
    if env:
        return Path(env).expanduser()
    return default_fmu_path().parent / "TopDrive.fmu"


def fmu_parameters(topdrive, initial_torque=0.0):
    """TopDrive FMU start values (parameters) equal to a Python TopDrive.

    ``initial_torque`` [N.m]: the drive's initial_torque if it has one, else this
    (the FMU has no 'balance the string' start; from rest it is 0).
    """
    c, d = topdrive.controller, topdrive.drive
    values = {
        "gear_ratio": d.gear_ratio,
        "motor_inertia": d.motor_inertia,
        "table_inertia": d.table_inertia,
        "motor_torque_limit": d.motor_torque_limit,
        "motor_torque_rate_limit": d.motor_torque_rate_limit,
        "initial_torque": d.initial_torque if d.initial_torque is not None else initial_torque,
    }
    values.update(topdrive_fmu_values(c))
    return values


class FmuTopDrive:
    """TopDrive.fmu with the interface of :class:`drillsim.components.TopDrive`.

    Parameters
    ----------
    parameters : dict
        TopDrive FMU start values (e.g. :func:`fmu_parameters`).
    damping : float, N.m.s/rad
        The drive's damping, for the Drillstring FMU (the TopDrive FMU has none).
    fmu : path, optional
        Default :func:`default_topdrive_path`.

    The FMU is instantiated at :meth:`reset` (its inputs at the start are the
    master's signals there); :meth:`close` frees it.
    """

    inputs = ("speed_setpoint", "surface_speed", "surface_torque")
    outputs = ("drive_torque", "motor_torque", "torque_command", "speed_reference")

    def __init__(self, parameters, damping, fmu=None):
        from .master import initial_values

        self.parameters = dict(parameters)
        self.damping = float(damping)
        self.path = Path(fmu) if fmu is not None else default_topdrive_path()
        v = initial_values(self.parameters, ["drive_inertia", "table_torque_limit"], fmu=self.path)
        self.inertia = v["drive_inertia"]
        self.slave = None

    @classmethod
    def like(cls, topdrive, fmu=None, initial_torque=0.0):
        """The FMU configured as the Python ``topdrive``."""
        return cls(fmu_parameters(topdrive, initial_torque), topdrive.drive.damping, fmu=fmu)

    def fmu_parameters(self):
        return {"drive_inertia": self.inertia, "drive_damping": self.damping}

    def reset(self, t0, inputs):
        from .instance import FmuInstance

        self.close()
        start = dict(self.parameters)
        start.update({k: inputs[k] for k in self.inputs if k in inputs})
        self.slave = FmuInstance.open(start, fmu=self.path, start_time=t0, name="topdrive")
        self._in = self.slave.real_port(list(self.inputs))
        self._out = self.slave.real_port(list(self.outputs))
        return self._read()

    def _read(self):
        return dict(zip(self.outputs, self.slave.read(self._out)))

    def step(self, t, dt, inputs):
        values = self._in[1]
        for i, name in enumerate(self.inputs):
            values[i] = inputs[name]
        self.slave.write(self._in)
        self.slave.do_step(t, dt)
        return self._read()

    def close(self):
        if self.slave is not None:
            self.slave.close()
            self.slave = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
