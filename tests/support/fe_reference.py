"""Independent numpy/scipy reference of the finite-element drillstring (test oracle).

Written from the thesis (Bashmal 2004, Appendix B, Tables B-2 ... B-12) in
closed form, entry by entry, and solved with scipy.linalg: it shares no code and
no numerics with the FMU, whose C side integrates the shape functions by Gauss
quadrature and solves its eigenproblems with its own Householder/QL routines.

Element DOFs (thesis eq. 3.8, 0-based here): u1 v1 w1 ty1 tz1 phi1 u2 v2 w2 ty2
tz2 phi2, with theta_z = v' and theta_y = -w' (so the w-plane matrices are the
v-plane ones with the rotation signs flipped).  Node 0 is the top.

Boundary conditions as the FMU documents them (and the thesis, Fig. 3.1): top
node clamped (speed mode: its rotation prescribed), lateral displacement locked
at the bit, at the node nearest the neutral point and at stabilizer nodes.

Gravitational stiffening (Tables B-6, B-7): in an element the static axial force
is T(x) = T2 + rho g A (l - x), T2 at its lower node.  The tables give
rho g A [Lt C - X'] with Lt the distance from the lower node to the neutral
point; both tables are the one formula below with Lt = T2 / (rho g A) signed
(positive in tension, negative in compression).
"""

import math

import numpy as np
import scipy.linalg as sl
from scipy.integrate import solve_ivp

# standard gravity, as the FMU (fmu-src/drillstring/constants.h); the thesis uses 9.81
GRAVITY = 9.80665

# Reference string A (thesis Table 5-1, docs/theory/fe.md)
STRING_A = {
    "pipe_length": 1000.0,
    "pipe_od": 0.127,
    "pipe_id": 0.095,
    "collar_length": 200.0,
    "collar_od": 0.2286,
    "collar_id": 0.0762,
    "density": 7850.0,
    "youngs_modulus": 210e9,
    "shear_modulus": 76.923e9,
}
# Thesis Table 5-3 (20 + 4 elements), rad/s
THESIS_TORSIONAL = [1.705, 10.1197, 19.8168, 29.7083, 39.699, 48.6099, 52.2853, 61.5118, 72.4139, 83.8122]
THESIS_AXIAL = [4.0076, 17.2617, 32.8832, 48.9437, 65.028, 79.0416, 87.6804, 102.2349, 119.8074, 138.3143]
# Thesis Table 5-2, 0 rpm, rad/s
THESIS_BENDING_0RPM = [0.1694, 0.3488, 0.4272, 0.5327, 0.7134, 0.8927, 0.951, 1.0879, 1.2761, 1.4663]

U, V, W, TY, TZ, PHI = range(6)


def section(od, id_):
    area = math.pi / 4 * (od**2 - id_**2)
    inertia = math.pi / 64 * (od**4 - id_**4)
    return area, inertia, 2 * inertia


def mesh(p, pipe_elements=20, collar_elements=4):
    """[(length, area, I, J)] from the top down."""
    els = [(p["pipe_length"] / pipe_elements,) + section(p["pipe_od"], p["pipe_id"])] * pipe_elements
    if p.get("collar_length", 0) > 0:
        els += [(p["collar_length"] / collar_elements,) + section(p["collar_od"], p["collar_id"])] * collar_elements
    return els


def hermite_slope_products(l):
    """C = int H'H'^T dx and X = int x H'H'^T dx over [0, l] (v-plane: v1 tz1 v2 tz2)."""
    c = np.array(
        [
            [36, 3 * l, -36, 3 * l],
            [3 * l, 4 * l * l, -3 * l, -l * l],
            [-36, -3 * l, 36, -3 * l],
            [3 * l, -l * l, -3 * l, 4 * l * l],
        ]
    ) / (30 * l)
    x = np.array(
        [
            [3 / 5, l / 10, -3 / 5, 0],
            [l / 10, l * l / 30, -l / 10, -l * l / 60],
            [-3 / 5, -l / 10, 3 / 5, 0],
            [0, -l * l / 60, 0, l * l / 10],
        ]
    )
    return c, x


def element(l, area, inertia, polar, t_bottom, p):
    """Element matrices M, K, G (G per unit spin) from Tables B-2 ... B-12."""
    rho, e, g = p["density"], p["youngs_modulus"], p["shear_modulus"]
    m, k, gy = np.zeros((12, 12)), np.zeros((12, 12)), np.zeros((12, 12))
    bar_m = np.array([[1 / 3, 1 / 6], [1 / 6, 1 / 3]]) * l  # Table B-8 (u), B-10
    bar_k = np.array([[1, -1], [-1, 1]]) / l  # Tables B-3, B-5
    for dof, mass, stiff in ((U, rho * area, e * area), (PHI, rho * polar, g * polar)):
        idx = [dof, 6 + dof]
        m[np.ix_(idx, idx)] += mass * bar_m
        k[np.ix_(idx, idx)] += stiff * bar_k
    mt = (
        l
        / 420
        * np.array(
            [
                [156, 22 * l, 54, -13 * l],
                [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                [54, 13 * l, 156, -22 * l],
                [-13 * l, -3 * l * l, -22 * l, 4 * l * l],
            ]
        )
    )  # B-8
    kb = (
        np.array(
            [
                [12, 6 * l, -12, 6 * l],
                [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                [-12, -6 * l, 12, -6 * l],
                [6 * l, 2 * l * l, -6 * l, 4 * l * l],
            ]
        )
        / l**3
    )  # B-2
    c, xx = hermite_slope_products(l)  # B-9
    lt = t_bottom / (rho * GRAVITY * area)  # B-6, B-7
    kg = rho * GRAVITY * area * ((lt + l) * c - xx)
    vplane, wplane = [V, TZ, 6 + V, 6 + TZ], [W, TY, 6 + W, 6 + TY]
    flip = np.diag([1.0, -1.0, 1.0, -1.0])  # theta_y = -w'
    for idx, t in ((vplane, np.eye(4)), (wplane, flip)):
        m[np.ix_(idx, idx)] += t @ (rho * area * mt + rho * inertia * c) @ t
        k[np.ix_(idx, idx)] += t @ (e * inertia * kb + kg) @ t
    # Table B-12 from the Lagrangian term rho J Omega int theta_z theta_y' dx, with
    # theta_z = H'.p (v-plane DOFs p) and theta_y = -w' = H'.(T s), T = -flip (w-plane
    # DOFs s): d/dt dL/ds' = rho J Omega T C p', -dL/dp = -rho J Omega C T s'
    tw = -flip
    gy[np.ix_(wplane, vplane)] = rho * polar * tw @ c
    gy[np.ix_(vplane, wplane)] = -rho * polar * c @ tw
    return m, k, gy


def assemble(p, pipe_elements=20, collar_elements=4, wob=1e5, stabilizers=(), bha_inertia=0.0, clamp_top_rotation=True):
    """Global M, K, G over the free DOFs; dict of free-index lists by family."""
    els = mesh(p, pipe_elements, collar_elements)
    nn = len(els) + 1
    n6 = 6 * nn
    m, k, g = np.zeros((n6, n6)), np.zeros((n6, n6)), np.zeros((n6, n6))
    rho = p["density"]
    # static axial force at the lower node of each element: weight below - WOB
    below, t_bottom = 0.0, []
    for l, a, _, _ in reversed(els):
        t_bottom.append(below - wob)
        below += rho * GRAVITY * a * l
    t_bottom.reverse()
    for e, (l, a, i, j) in enumerate(els):
        me, ke, ge = element(l, a, i, j, t_bottom[e], p)
        sl_ = slice(6 * e, 6 * e + 12)
        m[sl_, sl_] += me
        k[sl_, sl_] += ke
        g[sl_, sl_] += ge
    m[6 * (nn - 1) + PHI, 6 * (nn - 1) + PHI] += bha_inertia
    depth = np.concatenate([[0.0], np.cumsum([e[0] for e in els])])
    length = depth[-1]
    locked = {nn - 1, int(np.argmin(np.abs(depth - (length - neutral_height(p, wob, els)))))}
    for h in stabilizers:
        locked.add(int(np.argmin(np.abs(depth - (length - h)))))
    fixed = {U, V, W, TY, TZ} | ({PHI} if clamp_top_rotation else set())
    fixed = set(fixed) | {6 * node + d for node in locked for d in (V, W)}
    free = [i for i in range(n6) if i not in fixed]
    fam = {"axial": [], "torsion": [], "bending": []}
    for r, i in enumerate(free):
        d = i % 6
        fam["axial" if d == U else "torsion" if d == PHI else "bending"].append(r)
    ix = np.ix_(free, free)
    return m[ix], k[ix], g[ix], fam, free


def neutral_height(p, wob, els=None):
    """Height above the bit where the weight below equals the WOB."""
    els = els or mesh(p)
    below, h = 0.0, 0.0
    for l, a, _, _ in reversed(els):
        w = p["density"] * GRAVITY * a * l
        if below + w >= wob:
            return h + (wob - below) / (w / l)
        below += w
        h += l
    return h


def family_frequencies(p, family, n=5, **kw):
    """Lowest natural frequencies [rad/s] of one family (scipy.linalg.eigh)."""
    m, k, _, fam, _ = assemble(p, **kw)
    idx = np.ix_(fam[family], fam[family])
    w2 = sl.eigh(k[idx], m[idx], eigvals_only=True)
    return np.sqrt(np.abs(w2[:n])) * np.sign(w2[:n])


def bending_frequencies(p, omega, n=6, **kw):
    """Lowest bending frequencies at table speed omega from the complex
    eigenvalues of the first-order system (scipy.linalg.eig)."""
    m, k, g, fam, _ = assemble(p, **kw)
    b = fam["bending"]
    ix = np.ix_(b, b)
    mb, kb, gb = m[ix], k[ix], g[ix]
    nb = len(b)
    a = np.block([[np.zeros((nb, nb)), np.eye(nb)], [-np.linalg.solve(mb, kb), -omega * np.linalg.solve(mb, gb)]])
    lam = sl.eigvals(a)
    w = np.sort(np.abs(lam.imag[lam.imag > 0]))
    return w[:n]


def torsional_transient(
    p,
    omega,
    t_end,
    wob=1e5,
    kf=25e6,
    x0=1e-3,
    k=0.04,
    alpha1=2.0,
    alpha2=1.0,
    pipe_elements=20,
    collar_elements=4,
    t_eval=None,
):
    """Bit speed of the torsional chain under the thesis bit law (eq. 4.11-4.13),
    top turning at omega, started in steady rotation pre-twisted by the steady
    torque at W(theta_bit) (three fixed-point passes, as the FMU documents).
    The torsion family is exactly decoupled from the others in the linear model
    and the bit law reads only the bit's rotation, so this is the FMU's
    torsional response without the lateral and axial DOFs."""
    m, kk, _, fam, _ = assemble(p, pipe_elements, collar_elements, wob=wob)
    t = fam["torsion"]
    mt, kt = m[np.ix_(t, t)], kk[np.ix_(t, t)]
    minv = np.linalg.inv(mt)
    n = len(t)

    def f(w):
        return np.tanh(w) + alpha1 * w / (1 + alpha2 * w * w)

    def rhs(time, y):
        x, v = y[:n], y[n:]
        w_bit, theta = omega + v[-1], omega * time + x[-1]
        force = -kt @ x
        force[-1] -= k * (wob + kf * x0 * (1 - math.sin(theta))) * f(w_bit)
        return np.concatenate([v, minv @ force])

    els = mesh(p, pipe_elements, collar_elements)
    comp = np.cumsum([l / (p["shear_modulus"] * j) for l, _, _, j in els])
    theta = 0.0
    for _ in range(3):
        torque = k * (wob + kf * x0 * (1 - math.sin(theta))) * f(omega)
        theta = -torque * comp[-1]
    y0 = np.concatenate([-torque * comp, np.zeros(n)])
    sol = solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-10, t_eval=t_eval)
    return sol.t, omega + sol.y[2 * n - 1]
