"""Every model x bit_rock_law x friction_law: it runs, or it is refused at
fmi2ExitInitializationMode with a message naming both the model and the law.

The laws are one file each behind one operations table (fmu-src/drillstring/laws/),
shared by all models; the FE model's bit does not move axially, so the axial laws
(formation_contact, rgd) are refused for it.  A combination that runs must give
finite outputs with fmi2OK for 2 s of stick-slip drilling from rest at 1 ms steps.
"""

import itertools
import math

import numpy as np
import pytest

from fmu_session import Drillstring

MODELS = ["dlpm", "fe", "lumped"]
BIT_ROCK_LAWS = ["imposed_wob", "formation_contact", "rgd"]
FRICTION_LAWS = ["none", "karnopp_stribeck", "tanh_rational"]
REFUSED = {("fe", "formation_contact"), ("fe", "rgd")}
OUTPUTS = ["bit_speed", "surface_torque", "tob", "wob", "bit_angle", "twist", "bit_depth", "depth_of_cut"]

# a short FE string keeps the walk quick; the others use their defaults
START = {
    "fe": dict(pipe_length=1000.0, collar_length=200.0, fe_pipe_elements=8, fe_collar_elements=2),
    "dlpm": {},
    "lumped": {},
}


def configuration(model, bit_rock_law, friction_law):
    start = dict(
        START[model],
        string_model=model,
        bit_rock_law=bit_rock_law,
        friction_law=friction_law,
        drive_speed=60 * math.pi / 30,
    )
    if bit_rock_law == "rgd":
        start.update(bit_radius=0.108, wob_setpoint=0.0, hook_speed=30 / 3600)
    if bit_rock_law == "formation_contact":
        start.update(hook_speed=30 / 3600, formation_stiffness=50e6)
    return start


@pytest.mark.parametrize(
    "model,bit_rock_law,friction_law", list(itertools.product(MODELS, BIT_ROCK_LAWS, FRICTION_LAWS))
)
def test_combination_runs_or_is_refused_by_name(model, bit_rock_law, friction_law):
    ds = Drillstring(initialize=False, **configuration(model, bit_rock_law, friction_law))
    try:
        ds.fmu.enterInitializationMode()
        if (model, bit_rock_law) in REFUSED:
            from fmu_session import expect_error

            assert expect_error(ds.fmu.exitInitializationMode)
            errors = " ".join(ds.errors())
            assert f"bit_rock_law = {bit_rock_law}" in errors and f"string_model = {model}" in errors, errors
            return
        ds.fmu.exitInitializationMode()
        result = ds.run(2.0, h=1e-3, outputs=OUTPUTS)
        for name in OUTPUTS:
            assert np.all(np.isfinite(result[name])), name
        # the top turned: the surface angle (twist + bit angle) follows the 6.28 rad/s drive
        assert result["twist"][-1] + result["bit_angle"][-1] > 1.0
        assert not ds.errors()
    finally:
        ds.free()


@pytest.mark.parametrize("model", ["dlpm", "lumped"])
def test_rgd_gives_the_torque_whatever_the_friction_law(model):
    """rgd's torque on bit comes from the law itself (cutting and wear-flat forces),
    so friction_law must not change the result, bit for bit."""
    runs = []
    for friction_law in FRICTION_LAWS:
        with Drillstring(**configuration(model, "rgd", friction_law)) as ds:
            runs.append(ds.run(2.0, h=1e-3, outputs=["tob", "bit_speed"]))
    for other in runs[1:]:
        assert np.array_equal(runs[0]["tob"], other["tob"])
        assert np.array_equal(runs[0]["bit_speed"], other["bit_speed"])
    assert np.max(np.abs(runs[0]["tob"])) > 100.0  # the law did load the bit
