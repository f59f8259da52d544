"""Independent reference of axial string dynamics with distributed wall friction.

The oracle for the DLPM's axial friction nodes (issue 12: the drag along the axial
line of the axial bit-rock laws).  Written from the axial wave equation and the
Coulomb law, not from the FMU's C code, and with a different discretization: the FMU
joins lossless transmission lines by massless friction nodes on a characteristic
grid; this is a lumped-mass finite-difference chain stepped by leapfrog.

Model: a uniform pipe (E, rho, area A, length L) cut into ``cells`` cells of length
ds, each a point mass rho A ds at its centre, neighbours joined by springs EA / ds, the
top by a half-cell spring to the hook, whose displacement follows the prescribed
speed ``hook_speed(t)`` (down positive).  Below the last cell a half-cell spring holds
the BHA's point mass M with viscous damping C to ground (no friction on it, no bit
force: off bottom).  The line carries the departure from the static state, so gravity
does not appear; the hook load is the static one minus the compression in the top
spring.

Wall friction per cell: static level F_s = mu_s n ds with the side force per length n
(w sin(theta) in a straight hole), dynamic F_d = ratio F_s, and the Karnopp band in m/s
(the angular band times the outer radius, as the issue's law states it for the sliding
velocity).  A cell that was slower than the band is tested against F_s, otherwise F_d
opposes it.  The impulse is implicit (Moreau): with v_free the speed after the step
without friction, v_new = 0 if |v_free| <= dt F / m, else v_free - dt F sign(v_free) / m,
so friction never reverses or accelerates a cell.

Time step: leapfrog, dt = cfl ds / c (c = sqrt(E / rho)); the BHA damping at the mean of
the half-step speeds.  Wall work: sum of the friction impulses times the mean of the
speeds before and after them.
"""

import math

import numpy as np


def simulate_axial_wall_string(
    *,
    length,
    area,
    youngs_modulus,
    density,
    side_force,
    mu_static,
    ratio,
    band,
    bha_mass,
    bha_damping,
    hook_speed,
    t_end,
    cells=1000,
    cfl=0.9,
    sample=1e-3,
):
    """Hook-load departure and wall work sampled every ``sample`` s.

    side_force: N per metre [N/m] (a constant); band [m/s]; hook_speed(t) [m/s, down
    positive].  Returns dict(time, top_compression [N], wall_work [J], bit_speed [m/s]).
    """
    ds = length / cells
    c = math.sqrt(youngs_modulus / density)
    dt = cfl * ds / c
    # the samples land on the step grid
    per_sample = max(1, int(math.ceil(sample / dt)))
    dt = sample / per_sample
    m = density * area * ds
    k = youngs_modulus * area / ds  # a whole cell's spring
    k_half = 2 * k
    Fs = mu_static * side_force * ds
    Fd = ratio * Fs
    u = np.zeros(cells)  # cell displacements at t_n
    v = np.zeros(cells)  # speeds at t_n - dt/2
    u_top = 0.0
    u_bha = v_bha = 0.0
    work = 0.0
    n_samples = int(round(t_end / sample)) + 1
    out_t = np.arange(n_samples) * sample
    out_c = np.zeros(n_samples)
    out_w = np.zeros(n_samples)
    out_v = np.zeros(n_samples)
    step = 0
    for i in range(n_samples):
        if i > 0:
            for _ in range(per_sample):
                t = step * dt
                # compressions in the springs at t_n (down positive displacement)
                c_top = k_half * (u_top - u[0])
                c_in = k * (u[:-1] - u[1:])
                c_bot = k_half * (u[-1] - u_bha)
                force = np.empty(cells)
                force[0] = c_top
                force[1:] = c_in
                force[:-1] -= c_in
                force[-1] -= c_bot
                v_free = v + dt * force / m
                level = np.where(np.abs(v) < band, Fs, Fd)
                held = np.abs(v_free) <= dt * level / m
                v_new = np.where(held, 0.0, v_free - dt * level * np.sign(v_free) / m)
                # the friction impulse's work, at the mean speed over the step
                work += float(np.sum(m * (v_free - v_new) * 0.5 * (v_free + v_new)))
                v = v_new
                v_bha = (v_bha * (bha_mass / dt - 0.5 * bha_damping) + c_bot) / (bha_mass / dt + 0.5 * bha_damping)
                # the hook's speed over the step (held over a communication interval)
                u_top += dt * hook_speed(t)
                u += dt * v
                u_bha += dt * v_bha
                step += 1
        out_c[i] = k_half * (u_top - u[0])
        out_w[i] = work
        out_v[i] = v_bha
    return dict(time=out_t, top_compression=out_c, wall_work=out_w, bit_speed=out_v)


def simulate_coupled_wall_string(
    *,
    length,
    area,
    polar_moment,
    radius,
    youngs_modulus,
    shear_modulus,
    density,
    side_force,
    mu_static,
    ratio,
    band,
    bha_mass,
    bha_damping,
    bha_inertia,
    bha_torsion_damping,
    top_speed,
    hook_speed,
    t_end,
    cells=1000,
    cfl=0.9,
    sample=1e-3,
    initial_state="steady",
    joint=True,
):
    """The same chain turning too, the top at top_speed (constant), started in steady
    rotation at it (initial_state "steady") or at rest with the top's speed stepped at
    t = 0 ("rest"): each cell a disc of inertia rho J ds as well as a mass, its friction
    a vector at the contact against its sliding velocity (r omega, v).

    joint (the Coulomb law in two directions): the friction vector P / dt is bounded by
    the level, the static one while the sliding speed |(r omega, v)| at the step's start
    is inside the band, the dynamic one otherwise.  A cell is held if the impulse that
    stops it, (m_t r omega_free, m v_free) with m_t = rho J ds / r^2 the disc's mass at
    the contact (dt times the vector of the loads for a cell at rest), is within dt
    times the level; otherwise P has the level's magnitude and opposes the speed after
    the step (implicit, Moreau): u_i = u_free,i M_i s / (M_i s + L) with s = |u| the
    root of sum (M_i u_free,i / (M_i s + L))^2 = 1, so no component reverses.

    joint=False is the earlier per-direction law kept as the comparison: the direction
    from the speeds without friction (a predictor), the dynamic level's share, and
    while both speeds are inside the band each direction tested against the whole
    static level (a held cell carries up to sqrt(2) times it), each component clipped
    to its speed's stop.  The BHA adds inertia bha_inertia with viscous damping
    bha_torsion_damping in torsion, no friction.  Returns dict(time, top_compression
    [N], surface_torque [N.m], bit_speed [rad/s], bit_axial_speed [m/s]).
    """
    ds = length / cells
    c = math.sqrt(youngs_modulus / density)
    dt = cfl * ds / c  # the axial wave is the faster one
    per_sample = max(1, int(math.ceil(sample / dt)))
    dt = sample / per_sample
    m = density * area * ds
    inertia = density * polar_moment * ds
    k = youngs_modulus * area / ds
    kt = shear_modulus * polar_moment / ds
    Fs = mu_static * side_force * ds  # force levels [N]
    Fd = ratio * Fs
    omega = float(top_speed)
    theta = np.zeros(cells)
    theta_bha = theta_top = 0.0
    if initial_state == "rest":
        w = np.zeros(cells)
        w_bha = 0.0
    else:
        # steady rotation: every cell at omega, the torque in each spring the friction
        # below it plus the BHA damper's
        w = np.full(cells, omega)
        cell_torque = Fd * radius * (1.0 if abs(radius * omega) >= band else 0.0)
        below = bha_torsion_damping * omega + cell_torque * np.arange(cells, 0, -1)  # spring above cell i
        # the angles from the bit up: theta_bha = 0, the last half spring, then the inner springs
        theta[-1] = theta_bha + (bha_torsion_damping * omega) / (2 * kt)
        for i in range(cells - 2, -1, -1):
            theta[i] = theta[i + 1] + below[i + 1] / kt
        theta_top = theta[0] + below[0] / (2 * kt)
        w_bha = omega
    m_t = inertia / radius**2
    u = np.zeros(cells)
    v = np.zeros(cells)
    u_top = u_bha = v_bha = 0.0
    n_samples = int(round(t_end / sample)) + 1
    out_t = np.arange(n_samples) * sample
    out_c, out_T, out_w, out_v = (np.zeros(n_samples) for _ in range(4))
    step = 0
    for i in range(n_samples):
        if i > 0:
            for _ in range(per_sample):
                t = step * dt
                c_top = 2 * k * (u_top - u[0])
                c_in = k * (u[:-1] - u[1:])
                c_bot = 2 * k * (u[-1] - u_bha)
                force = np.empty(cells)
                force[0] = c_top
                force[1:] = c_in
                force[:-1] -= c_in
                force[-1] -= c_bot
                t_top = 2 * kt * (theta_top - theta[0])
                t_in = kt * (theta[:-1] - theta[1:])
                t_bot = 2 * kt * (theta[-1] - theta_bha)
                torque = np.empty(cells)
                torque[0] = t_top
                torque[1:] = t_in
                torque[:-1] -= t_in
                torque[-1] -= t_bot
                v_free = v + dt * force / m
                w_free = w + dt * torque / inertia
                if joint:
                    level = np.where(np.hypot(radius * w, v) < band, Fs, Fd)
                    w, v = joint_coulomb(radius * w_free, v_free, m_t, m, dt * level)
                    w = w / radius
                else:
                    slide = np.hypot(radius * w_free, v_free)
                    slow = (np.abs(v) < band) & (np.abs(radius * w) < band)
                    level = np.where(slow, Fs, Fd)
                    safe = np.where(slide > 0, slide, 1.0)
                    f_axial = np.where(slide > 0, level * np.abs(v_free) / safe, 0.0)
                    f_tangential = np.where(slide > 0, level * np.abs(radius * w_free) / safe, 0.0)
                    # inside the band each direction held while its load stays within the static level
                    f_axial = np.where(slow, level, f_axial)
                    f_tangential = np.where(slow, level, f_tangential)
                    dv = dt * f_axial / m
                    dw = dt * f_tangential * radius / inertia
                    v = np.where(np.abs(v_free) <= dv, 0.0, v_free - dv * np.sign(v_free))
                    w = np.where(np.abs(w_free) <= dw, 0.0, w_free - dw * np.sign(w_free))
                v_bha = (v_bha * (bha_mass / dt - 0.5 * bha_damping) + c_bot) / (bha_mass / dt + 0.5 * bha_damping)
                w_bha = (w_bha * (bha_inertia / dt - 0.5 * bha_torsion_damping) + t_bot) / (
                    bha_inertia / dt + 0.5 * bha_torsion_damping
                )
                u_top += dt * hook_speed(t)
                u += dt * v
                u_bha += dt * v_bha
                theta_top += dt * omega
                theta += dt * w
                theta_bha += dt * w_bha
                step += 1
        out_c[i] = 2 * k * (u_top - u[0])
        out_T[i] = 2 * kt * (theta_top - theta[0])
        out_w[i] = w_bha
        out_v[i] = v_bha
    return dict(time=out_t, top_compression=out_c, surface_torque=out_T, bit_speed=out_w, bit_axial_speed=out_v)


def joint_coulomb(ut_free, v_free, m_t, m, impulse):
    """The speeds (tangential at the contact, axial) after a friction impulse whose
    magnitude is at most ``impulse`` (per cell), against the motion: zero if the
    impulse that stops the cell, (m_t ut_free, m v_free), is within it; otherwise the
    impulse opposes the speed after it.  With M = (m_t, m) and L the impulse, the speed
    after it is u_i = u_free,i M_i s / (M_i s + L) where s = |u| solves
    g(s) = sum (M_i u_free,i / (M_i s + L))^2 - 1 = 0: g falls and is convex, so Newton
    from below, starting at |u_free| - L / min(M) (no component loses more than
    L / M_i), rises to the root."""
    pt, pa = m_t * ut_free, m * v_free
    held = np.hypot(pt, pa) <= impulse
    s = np.maximum(np.hypot(ut_free, v_free) - impulse / min(m_t, m), 0.0)
    for _ in range(60):
        den_t, den_a = m_t * s + impulse, m * s + impulse
        qt, qa = pt / den_t, pa / den_a
        g = qt * qt + qa * qa - 1.0
        slope = -2.0 * (qt * qt * m_t / den_t + qa * qa * m / den_a)
        step = np.where(held, 0.0, g / np.where(held, -1.0, slope))  # a held cell's slope may be 0
        s = np.maximum(s - step, 0.0)
        if np.max(np.abs(step)) <= 1e-13 * (np.max(s) + 1e-300):
            break
    ut = np.where(held, 0.0, ut_free * m_t * s / (m_t * s + impulse))
    v = np.where(held, 0.0, v_free * m * s / (m * s + impulse))
    return ut, v
