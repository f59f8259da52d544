"""The controller catalogue: every controller type drillsim can name, in one registry.

Each :class:`ControllerType` says, for one type, what a scenario's
``[controller]`` table may hold and how it is tuned
(:meth:`drillsim.scenario.Scenario.build`), how the HIL protocol describes it in
HELLO and rebuilds it on the other side (:func:`controller_config`,
:func:`controller_from_config`), and which parameters of the TopDrive FMU
equal it (:func:`topdrive_fmu_values`).

``prescribed_speed`` is no controller but the FMU's speed mode (an ideal drive);
``pi`` is an untuned PI (the law of stiff_pi), known to the HIL protocol but not
to scenario files.
"""

import math
from dataclasses import dataclass
from typing import Callable

from . import components as comp

__all__ = [
    "ControllerType",
    "CONTROLLERS",
    "CONTROLLER_TYPES",
    "SCENARIO_ALIASES",
    "scenario_keys",
    "controller_type",
    "tune",
    "controller_config",
    "controller_from_config",
    "topdrive_fmu_values",
]


@dataclass(frozen=True)
class ControllerType:
    """One controller type of the catalogue.

    name : str
    cls : type or None
        Its class in :mod:`drillsim.components` (None: prescribed_speed).
    keys : tuple of str
        The keys of a scenario's [controller] table of this type.
    in_scenarios : bool
        Whether a scenario file may name it.
    tune : callable (params, z, w1, inertia) -> controller
        The controller of a [controller] table ('auto' values tuned against the
        pipe impedance z [N.m.s/rad], the first torsional frequency w1 [rad/s]
        and the drive inertia [kg.m2]).
    config : callable controller -> dict
        Its parameters in a HIL HELLO (after 'type', which is the controller's kind).
    build : callable (HIL description, integral_limit) -> controller
    fmu_values : callable controller -> dict
        The TopDrive FMU's controller parameters ('controller' and its gains).
    """

    name: str
    cls: type = None
    keys: tuple = ()
    in_scenarios: bool = True
    tune: Callable = None
    config: Callable = None
    build: Callable = None
    fmu_values: Callable = None


def _value(p, key, auto):
    x = p.get(key, "auto")
    return auto if x == "auto" else x


def _stiff_gains(p, z, inertia):
    kp_auto, _ = comp.stiff_pi_gains(z, inertia)
    kp = _value(p, "kp", kp_auto)
    return kp, _value(p, "ki", kp * kp / (4.0 * inertia))


def _tune_soft_torque(p, z, w1, inertia):
    f_t = _value(p, "stick_slip_frequency", w1 / (2 * math.pi))
    kp_auto, ki_auto = comp.soft_torque_gains(z, inertia, f_t)
    return comp.PIController(_value(p, "kp", kp_auto), _value(p, "ki", ki_auto), "soft_torque")


def _tune_z_torque(p, z, w1, inertia):
    kp, ki = _stiff_gains(p, z, inertia)
    return comp.ZTorque(
        kp, ki, _value(p, "impedance", z), p.get("torque_highpass", 0.2), p.get("min_speed_fraction", 0.5)
    )


def _pi_config(c):
    return {**c.parameters(), "integral_limit": c.integral_limit}


def _pi_type(name, keys, tune, fmu_name, in_scenarios=True):
    return ControllerType(
        name,
        comp.PIController,
        keys,
        in_scenarios,
        tune,
        _pi_config,
        build=lambda config, limit: comp.PIController(config["kp"], config["ki"], name, integral_limit=limit),
        fmu_values=lambda c: {"controller": fmu_name, "kp": c.kp, "ki": c.ki},
    )


_TYPES = [
    ControllerType("prescribed_speed"),
    ControllerType(
        "constant_torque",
        comp.ConstantTorque,
        ("torque",),
        tune=lambda p, z, w1, inertia: comp.ConstantTorque(p.get("torque", 0.0)),
        config=lambda c: {"torque": c.torque},
        build=lambda config, limit: comp.ConstantTorque(config["torque"]),
        fmu_values=lambda c: {"controller": "constant_torque", "constant_torque": c.torque},
    ),
    _pi_type(
        "stiff_pi",
        ("kp", "ki"),
        lambda p, z, w1, inertia: comp.PIController(*_stiff_gains(p, z, inertia), "stiff_pi"),
        "stiff_pi",
    ),
    _pi_type("soft_torque", ("kp", "ki", "stick_slip_frequency"), _tune_soft_torque, "soft_torque"),
    ControllerType(
        "z_torque",
        comp.ZTorque,
        ("kp", "ki", "impedance", "torque_highpass", "min_speed_fraction"),
        tune=_tune_z_torque,
        config=_pi_config,
        build=lambda config, limit: comp.ZTorque(
            config["kp"],
            config["ki"],
            config["impedance"],
            config["torque_highpass"],
            config["min_speed_fraction"],
            integral_limit=limit,
        ),
        fmu_values=lambda c: {
            "controller": "z_torque",
            "kp": c.kp,
            "ki": c.ki,
            "impedance": c.z,
            "torque_highpass": c.torque_highpass,
            "min_speed_fraction": c.min_speed_fraction,
        },
    ),
    # an untuned PI: the TopDrive FMU runs it as its stiff_pi (the same law)
    _pi_type("pi", ("kp", "ki"), None, "stiff_pi", in_scenarios=False),
]

#: name -> ControllerType, every type drillsim knows.
CONTROLLERS = {t.name: t for t in _TYPES}

#: Controller types of a scenario's [controller] table.
CONTROLLER_TYPES = tuple(t.name for t in _TYPES if t.in_scenarios)

#: Other names a scenario file may use for a type.
SCENARIO_ALIASES = {"soft_speed": "soft_torque"}


def scenario_keys():
    """name -> the keys of its [controller] table, for every type a scenario may name."""
    return {t.name: t.keys for t in _TYPES if t.in_scenarios}


def tune(name, params, z, w1, inertia):
    """The controller of a scenario's [controller] table of type ``name`` (see
    :attr:`ControllerType.tune`)."""
    return CONTROLLERS[name].tune(dict(params), z, w1, inertia)


def controller_type(controller):
    """The ControllerType of a controller object: the one of its ``kind`` if it is of
    that type's class, else the first of its class (a PI of another kind: stiff_pi);
    None for a class the catalogue does not know."""
    t = CONTROLLERS.get(getattr(controller, "kind", None))
    if t is not None and t.cls is not None and isinstance(controller, t.cls):
        return t
    for cls in type(controller).__mro__:
        for t in _TYPES:
            if t.cls is cls:
                return t
    return None


def controller_config(controller):
    """The JSON-able description of a drillsim controller, for HELLO."""
    t = controller_type(controller)
    if t is None:
        raise ValueError(f"no HIL description for {type(controller).__name__}")
    return {"type": controller.kind, **t.config(controller)}


def controller_from_config(config):
    """A drillsim controller from a HELLO 'controller' description."""
    kind = config["type"]
    t = CONTROLLERS.get(kind)
    if t is None or t.build is None:
        raise ValueError(f"unknown controller type {kind!r}")
    return t.build(config, config.get("integral_limit", math.inf))


def topdrive_fmu_values(controller):
    """The TopDrive FMU's 'controller' and gain parameters equal to ``controller``."""
    t = controller_type(controller)
    if t is None:
        raise ValueError(f"the TopDrive FMU has no controller like {type(controller).__name__}")
    return t.fmu_values(controller)
