"""FMU start values of the FE model's bench case, shared by tests and bench/fe_bench.py.

String A of the thesis (1000 m of pipe, 200 m of collar) with the thesis bit law
(tanh_rational) at 100 rpm from the steady state: its bit keeps turning."""

import math

RPM = 2 * math.pi / 60

STRING_A_100RPM = dict(
    string_model="fe",
    initial_state="steady",
    friction_law="tanh_rational",
    pipe_length=1000.0,
    pipe_id=0.095,
    collar_length=200.0,
    bha_inertia=0.0,
    bha_damping=0.0,
    wob_setpoint=1e5,
    drive_speed=100 * RPM,
)
