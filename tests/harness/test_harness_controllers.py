"""Stick-slip mitigation at the reference operating point, through the harness master.

The examples stiff_pi.toml, soft_torque.toml and ztorque.toml: reference string
B at 60 RPM and WOB 97,347 N from rest (docs/theory/dlpm.md), the drive
of reference string B (930 kg.m2, 425 N.m.s/rad) with 50 kN.m / 250 kN.m/s at
the table, 60 s at 1 ms, indices after a 20 s transient.  The issue's claim:
against a stiff PI (full stick-slip: UTR 1), SoftTorque cuts the UTR at least
in half and the stuck fraction to under a third; Z-Torque likewise.

Measured (printed with -s): stiff PI stuck 0.34, UTR 1.00, severity 1.33;
SoftTorque stuck 0.00, UTR 0.14; Z-Torque stuck 0.00, UTR 0.08.
"""

import pytest

from drillsim.indices import stick_slip_indices
from drillsim.scenario import load_scenario, run_scenario
from harness_cli import EXAMPLES

FILES = {"stiff_pi": "stiff_pi.toml", "soft_torque": "soft_torque.toml", "z_torque": "ztorque.toml"}


@pytest.fixture(scope="module")
def indices():
    out = {}
    for kind in ("stiff_pi", "soft_torque", "z_torque"):
        scenario = load_scenario(EXAMPLES / FILES[kind])
        assert scenario.controller_type == kind and scenario.transient == 20.0
        result, built = run_scenario(scenario)
        out[kind] = stick_slip_indices(
            result["time"], result["bit_speed"], result["surface_speed"], stuck=result["stuck"], transient=20.0
        )
        print(
            f"\n{kind}: stuck {out[kind]['stuck_fraction']:.3f}, UTR {out[kind]['utr']:.3f}, "
            f"severity {out[kind]['severity']:.3f}, reflection at f_t "
            f"{built['tuning']['reflection_at_stick_slip_frequency']:.3f}"
        )
    return out


def test_stiff_pi_shows_full_stick_slip_at_60_rpm(indices):
    ix = indices["stiff_pi"]
    assert ix["utr"] == pytest.approx(1.0)
    assert ix["stuck_fraction"] > 0.2
    assert 2.0 <= ix["peak_ratio"] <= 3.0  # docs/theory/dlpm.md: slip peaks at 2-3x the table speed


@pytest.mark.parametrize("kind", ["soft_torque", "z_torque"])
def test_impedance_matched_controllers_halve_utr_and_cut_sticking_below_a_third(indices, kind):
    stiff, ix = indices["stiff_pi"], indices[kind]
    assert ix["utr"] <= 0.5 * stiff["utr"]
    assert ix["stuck_fraction"] < stiff["stuck_fraction"] / 3.0
    assert ix["mean_surface_speed"] == pytest.approx(stiff["mean_surface_speed"], rel=0.03)
