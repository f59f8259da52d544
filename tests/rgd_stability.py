"""Closed-form steady drilling of the Richard-Germay-Detournay law and the linear
stability of that steady state for a lumped chain (test oracles, no time stepping).

Steady drilling at bit speed Omega and rate of penetration V (physics.md, RGD):
the bit turns by 2 pi/N in t_N = 2 pi/(N Omega), so the depth of cut per
revolution is d = 2 pi V / Omega, and with the wear flats fully in contact

    W = zeta eps a d + sigma a l,     T = eps a^2 d / 2 + mu gamma a (sigma a l) / 2.

Linear stability (written for this test from the law, not from the C code): a
speed-driven top (disc 1), discs 2..n with springs k, dampers c, ground dampers
cg; the bit (disc n) carries the RGD torque; an axial mass M on a spring ka and
damper ca to a hook moving at V.  With phi = Omega t + psi and x = V t + xi the
delay t_N solves phi(t) - phi(t - t_N) = 2 pi/N, so to first order
t_N = tau - (psi - psi_tau)/Omega and the depth of cut varies by

    delta d = N [(xi - xi_tau) - (V/Omega)(psi_n - psi_n,tau)],   tau = 2 pi/(N Omega),

which enters the bit as delta T = eps a^2 delta d / 2 and delta W = zeta eps a delta d.
With e^(lambda t) the characteristic matrix D(lambda) is

    torsion:  (lambda^2 J + lambda C + K) Psi + e_n [T_d N (1 - e^(-lambda tau)) (Xi - (V/Omega) psi_n)] = 0
    axial:    (M lambda^2 + ca lambda + ka) Xi + W_d N (1 - e^(-lambda tau)) (Xi - (V/Omega) psi_n) = 0

(T_d = eps a^2/2, W_d = zeta eps a).  The steady state is unstable if det D has a
zero with Re lambda > 0; they are counted by the argument principle along the
imaginary axis: f = det D / (lambda + s)^(2m) tends to prod(J) M / 1 on the
right half-plane's large semicircle (the delay terms are bounded there), so the
number of right-half-plane zeros is the winding of f(i w) for w from +inf to -inf.
"""

import math

import numpy as np


def steady(omega, v, a, eps, zeta, sigma, wear, mu, gamma):
    """(d, W, T) of steady drilling with the wear flats in full contact."""
    d = 2 * math.pi * v / omega
    contact = sigma * a * wear
    return d, zeta * eps * a * d + contact, 0.5 * eps * a * a * d + 0.5 * mu * gamma * a * contact


def characteristic_matrix(lam, chain, axial, law, omega, v):
    """D(lambda) for an array of complex lambda (shape (..., m+1, m+1)).
    chain = (J[2..n], k[1..n-1], c[1..n-1], cg[2..n]) with disc 1 clamped (its speed
    is prescribed); axial = (M, ka, ca); law = (N, a, eps, zeta)."""
    J, k, c, cg = (np.asarray(x, float) for x in chain)
    lam = np.asarray(lam, complex)[..., None, None]
    m = len(J)
    M, ka, ca = axial
    blades, a, eps, zeta = law
    tau = 2 * math.pi / (blades * omega)
    D = np.zeros(lam.shape[:-2] + (m + 1, m + 1), complex)
    l = lam[..., 0, 0]
    for i in range(m):
        # disc i+2 of the chain: spring/damper k[i], c[i] above it, k[i+1], c[i+1] below
        D[..., i, i] = l * l * J[i] + l * cg[i] + (k[i] + l * c[i])
        if i + 1 < m:
            D[..., i, i] += k[i + 1] + l * c[i + 1]
            D[..., i, i + 1] = D[..., i + 1, i] = -(k[i + 1] + l * c[i + 1])
    g = blades * (1 - np.exp(-l * tau))
    Td, Wd = 0.5 * eps * a * a, zeta * eps * a
    D[..., m - 1, m] += Td * g
    D[..., m - 1, m - 1] += -Td * g * v / omega
    D[..., m, m] = M * l * l + ca * l + ka + Wd * g
    D[..., m, m - 1] = -Wd * g * v / omega
    return D


def unstable_roots(chain, axial, law, omega, v, w_max=2000.0, n=400001, s=1.0):
    """Number of characteristic roots with Re > 0 (argument principle)."""
    m = len(chain[0]) + 1
    w = np.linspace(w_max, -w_max, n)
    vals = np.linalg.det(characteristic_matrix(1j * w, chain, axial, law, omega, v)) / (1j * w + s) ** (2 * m)
    phase = np.unwrap(np.angle(vals))
    return int(round((phase[-1] - phase[0]) / (2 * math.pi)))
