r"""Depth-averaged SPH on the terrain surface z = b(x, y): the physics terms.

Particles carry a water volume :math:`V_i` [m^3] and move in the grid's
horizontal coordinates :math:`x^k` with velocity :math:`v^k = dx^k/dt` on the
surface z = b(x, y), whose metric is :math:`g_{kl} = \delta_{kl} + b_k b_l`,
:math:`J = \sqrt{1 + |\nabla b|^2}`. Everything follows from the Lagrangian
(per unit water density)

.. math:: L = \sum_i V_i \left[ \tfrac12 g_{kl}(x_i) v_i^k v_i^l - g\,b(x_i)
          - \phi_i \right], \qquad \phi_i = \frac{g\, d_i}{2 J_i^2},

where :math:`d_i = \sum_j V_j W(|x_i - x_j|, h_i)` is the vertical water depth
(volume per unit horizontal area) and :math:`\phi` the hydrostatic energy of a
column on a slope (:math:`\tfrac12 g \cos\theta\, d_n`, normal depth
:math:`d_n = d/J`). The smoothing length follows the depth,
:math:`h_i = \eta \sqrt{V_i / d_i}`, solved to consistency
(:func:`solve_smoothing_length`) with the grad-h factor
:math:`\Omega_i = 1 + \frac{h_i}{2 d_i} \sum_j V_j \partial W_{ij}/\partial h_i`
(Price 2012, J. Comput. Phys. 231:759). The Euler-Lagrange equations give the
covector force per unit mass (:func:`pair_forces`, :func:`accelerations`)

.. math:: f_l = -\sum_j V_j \left[\frac{\phi'_i}{\Omega_i} \partial_l W_{ij}(h_i)
          + \frac{\phi'_j}{\Omega_j} \partial_l W_{ij}(h_j)\right]
          + \frac{g d_i}{J_i^3}\partial_l J_i - g\, b_l,
          \qquad \phi' = \frac{g}{2J^2},\ \partial_l J = \frac{b_k b_{kl}}{J},

and the acceleration :math:`a^k = g^{kl} f_l - \Gamma^k_{ml} v^m v^l` with
:math:`g^{kl} = \delta_{kl} - b_k b_l / J^2` and
:math:`\Gamma^k_{ml} v^m v^l = b_k (v \cdot K v) / J^2`. On a flat bed this is
the SWE-SPH of Rodriguez-Paz & Bonet (2005, Comput. Struct. 83:1396); for one
particle on a plane of angle theta it gives the along-slope acceleration
g sin(theta). The energy
:math:`E = \sum_i V_i [\tfrac12 g_{kl} v^k v^l + g b_i + \phi_i]`
(:func:`energy`) is conserved by the pair and bed terms.

Dissipation: Monaghan (1992) artificial viscosity for shocks (added to the pair
force) and Manning friction along the surface velocity,
:math:`c_f = g n^2 |V| / d_n^{4/3}`, applied implicitly
(:func:`apply_friction`), so thin films on steep rough beds cannot blow up.

All pair loops run over the rows of a CSR pair list
(:mod:`landlab_sph.engine.pairlist`), one row per real particle, in ``prange``, and
write only to their own row: results do not depend on the thread count.
"""

import math

import numpy as np

from landlab_sph.engine._numba import jit, jit_inline, pjit, prange
from landlab_sph.engine.kernels import CUBIC, WENDLAND, kernel_dwdh, kernel_f, kernel_w

__all__ = [
    "solve_smoothing_length",
    "pair_forces",
    "pair_table",
    "tangential_accelerations",
    "accelerations",
    "apply_friction",
    "per_particle",
    "energy",
    "stable_time_step",
    "cell_means_at_nodes",
]


@jit_inline
def _density_and_derivative(k, h, first, count, nbr, xk, yk, x, y, vol, kind):
    """d(h) = sum_j V_j W(r_kj, h) over the pairs of row k, and dd/dh.

    Kernels are evaluated at unit smoothing length (W(r, h) = h^-2 W(r/h, 1),
    dW/dh(r, h) = h^-3 dW/dh(r/h, 1) in 2D): one division per row, none per pair.
    Pairs outside the support are not skipped: the kernels give 0 there, and
    the loop has no data-dependent branch.
    """
    d = 0.0
    dd = 0.0
    inv_h = 1.0 / h
    for p in range(first[k], first[k] + count[k]):
        j = nbr[p]
        dx = xk - x[j]
        dy = yk - y[j]
        q = math.sqrt(dx * dx + dy * dy) * inv_h
        v = vol[j]
        d += v * kernel_w(kind, q, 1.0, 2)
        dd += v * kernel_dwdh(kind, q, 1.0, 2)
    return d * inv_h * inv_h, dd * inv_h * inv_h * inv_h


@jit_inline
def _grad_h(h, d, dd, cap):
    """The grad-h factor Omega (1 at the cap)."""
    return 1.0 if h >= cap else 1.0 + h / (2.0 * d) * dd


@jit_inline
def _newton(k, h, d, dd, first, count, nbr, rows, x, y, vol, cap, target, kind, tol):
    """Newton's iteration of :func:`solve_smoothing_length` for row k from h
    and its ``d, dd``: ``(h, depth, omega, steps)``."""
    i = rows[k]
    steps = 0
    for it in range(30):
        g = d * h * h - target
        if abs(g) <= tol * target:
            break
        dg = dd * h * h + 2.0 * h * d
        if dg > 0.0:
            h_new = h - g / dg
        else:
            h_new = h * (1.25 if g < 0.0 else 0.8)
        h_new = min(max(h_new, 0.8 * h), 1.25 * h, cap)
        steps = it + 1
        if h_new == h:
            break
        h = h_new
        d, dd = _density_and_derivative(k, h, first, count, nbr, x[i], y[i], x, y, vol, kind)
    return h, d, _grad_h(h, d, dd, cap), steps


@pjit
def _solve_first(first, count, nbr, rows, x, y, vol, h_guess, h_cap, eta, kind, tol):
    """The depth at the first guess of every row; rows that converge there are
    done (``out``: h, depth, omega, 0), the others are flagged in ``todo`` with
    ``out``: h, depth, dd/dh."""
    m = rows.shape[0]
    out = np.empty((4, m))
    todo = np.zeros(m, dtype=np.bool_)
    for k in prange(m):
        i = rows[k]
        h = min(h_guess[k], h_cap[k])
        # one call per kernel, each with a constant code: inlined, the code
        # folds and the pair loop has no kernel branch (see jit_inline)
        if kind == WENDLAND:
            d, dd = _density_and_derivative(k, h, first, count, nbr, x[i], y[i], x, y, vol, WENDLAND)
        else:
            d, dd = _density_and_derivative(k, h, first, count, nbr, x[i], y[i], x, y, vol, CUBIC)
        target = eta * eta * vol[i]
        out[0, k], out[1, k] = h, d
        if abs(d * h * h - target) <= tol * target:  # as the iteration's own test
            out[2, k], out[3, k] = _grad_h(h, d, dd, h_cap[k]), 0.0
        else:
            out[2, k] = dd
            todo[k] = True
    return out, todo


@pjit
def _solve_rest(todo, start, first, count, nbr, rows, x, y, vol, h_cap, eta, kind, tol):
    """Newton's iteration for the rows ``todo`` from ``start`` (h, depth,
    dd/dh of :func:`_solve_first`): ``(4, len(todo))`` of h, depth, omega, steps."""
    out = np.empty((4, todo.shape[0]))
    for t in prange(todo.shape[0]):
        k = todo[t]
        h, d, dd = start[0, k], start[1, k], start[2, k]
        target = eta * eta * vol[rows[k]]
        if kind == WENDLAND:
            row = _newton(k, h, d, dd, first, count, nbr, rows, x, y, vol, h_cap[k], target, WENDLAND, tol)
        else:
            row = _newton(k, h, d, dd, first, count, nbr, rows, x, y, vol, h_cap[k], target, CUBIC, tol)
        out[0, t], out[1, t], out[2, t], out[3, t] = row
    return out


def solve_smoothing_length(first, count, nbr, rows, x, y, vol, h_guess, h_cap, eta, kind, tol):
    r"""Solve :math:`h_k = \eta \sqrt{V_k / d_k(h_k)}` for each row of a pair list.

    Row k is the particle ``rows[k]`` of the sorted arrays ``x, y, vol``.
    Newton iteration on :math:`g(h) = d(h)\,h^2 - \eta^2 V_k` from ``h_guess``,
    steps limited to a factor 1.25 and h kept in (0, h_cap] (the pair lists
    must hold every particle within ``SUPPORT * h_cap``). A particle with too
    few neighbours for a consistent h (a lone particle: d h^2 is then constant)
    ends at its cap; its grad-h factor is then 1. ``kind`` is the kernel code
    (each kernel has its own compiled pair loop, see :data:`landlab_sph.engine._numba.jit_inline`).

    The rows are solved in two parallel passes: the depth at every row's first
    guess, then the iteration of the rows that did not converge there (13 %
    on the 100k-particle dam break), so that the threads share those evenly
    (they gather where the water moves; one pass over all rows ran 1.3x
    faster on 2 threads than on 1, the two passes 1.7x).

    Returns ``(h, depth, omega, iterations)`` per row [m, m, -, -];
    ``iterations`` is the largest number of Newton steps any row took.
    """
    out, todo = _solve_first(first, count, nbr, rows, x, y, vol, h_guess, h_cap, eta, kind, tol)
    todo = np.flatnonzero(todo)
    if todo.size:
        out[:, todo] = _solve_rest(todo, out, first, count, nbr, rows, x, y, vol, h_cap, eta, kind, tol)
    return out[0], out[1], out[2], int(out[3].max()) if out.shape[1] else 0


PAIR_DATA = ("x", "y", "vx", "vy", "volume", "h", "inv_h", "pterm", "cs", "depth")
"""Columns of the per-particle table :func:`pair_forces` reads (one row per
sorted particle, so that a neighbour's data is one contiguous read), written
by :func:`pair_table`."""


@pjit
def pair_table(row_of_slot, flip_of_slot, spos, volume, h, vx, vy, omega, depth, bx, by, g):
    r"""The (n_sorted, 10) table of :data:`PAIR_DATA` for :func:`pair_forces`.

    Slot s of the sorted particles (real and ghost) takes the values of
    particle ``row_of_slot[s]`` (per-particle arrays ``h, vx, vy, omega, depth,
    bx, by``), with the velocity components of a mirror ghost reversed where
    ``flip_of_slot[s]`` has bit 0 (x) or bit 1 (y); ``spos`` and ``volume`` are
    already sorted. ``pterm`` = :math:`g / (2 J^2 \Omega h^4)`, ``cs`` =
    :math:`\sqrt{g d} / J`.
    """
    m = row_of_slot.shape[0]
    out = np.empty((m, 10))
    for s in prange(m):
        k = row_of_slot[s]
        f = flip_of_slot[s]
        hk = h[k]
        j2 = 1.0 + bx[k] * bx[k] + by[k] * by[k]
        h2 = hk * hk
        out[s, 0] = spos[s, 0]
        out[s, 1] = spos[s, 1]
        out[s, 2] = -vx[k] if f & 1 else vx[k]
        out[s, 3] = -vy[k] if f & 2 else vy[k]
        out[s, 4] = volume[s]
        out[s, 5] = hk
        out[s, 6] = 1.0 / hk
        out[s, 7] = g / (2.0 * j2 * omega[k] * (h2 * h2))
        out[s, 8] = math.sqrt(g * depth[k] / j2)
        out[s, 9] = depth[k]
    return out


@jit_inline
def _row_forces(k, first, count, nbr, rows, data, alpha, kind):
    """Pair force of row k of :func:`pair_forces` and its fastest approach: ``(fx, fy, approach)``."""
    i = rows[k]
    xi = data[i, 0]
    yi = data[i, 1]
    vxi = data[i, 2]
    vyi = data[i, 3]
    hi = data[i, 5]
    inv_hi = data[i, 6]
    pi = data[i, 7]
    ci = data[i, 8]
    di = data[i, 9]
    sx = 0.0
    sy = 0.0
    mu_min = 0.0
    for p in range(first[k], first[k] + count[k]):
        j = nbr[p]
        ddx = xi - data[j, 0]
        ddy = yi - data[j, 1]
        r2 = ddx * ddx + ddy * ddy
        r = math.sqrt(r2)
        c = pi * kernel_f(kind, r * inv_hi, 1.0, 2) + data[j, 7] * kernel_f(kind, r * data[j, 6], 1.0, 2)
        vr = (vxi - data[j, 2]) * ddx + (vyi - data[j, 3]) * ddy
        hb = 0.5 * (hi + data[j, 5])
        inv_hb = 1.0 / hb
        mu = hb * min(vr, 0.0) / (r2 + 0.01 * hb * hb)
        f_hb = kernel_f(kind, r * inv_hb, 1.0, 2) * (inv_hb * inv_hb) * (inv_hb * inv_hb)
        c -= alpha * (ci + data[j, 8]) * mu / (di + data[j, 9]) * f_hb
        vj = data[j, 4]
        # pairs within the support of h-bar (and not the entries of particles that left, with no volume)
        mu_min = min(mu_min, mu if f_hb != 0.0 and vj > 0.0 else 0.0)
        sx -= vj * c * ddx
        sy -= vj * c * ddy
    return sx, sy, -mu_min


@pjit
def _forces_rows(first, count, nbr, rows, data, alpha, kind):
    m = rows.shape[0]
    out = np.empty((3, m))
    for k in prange(m):
        if kind == WENDLAND:  # a constant code per call, as in _solve_first
            out[0, k], out[1, k], out[2, k] = _row_forces(k, first, count, nbr, rows, data, alpha, WENDLAND)
        else:
            out[0, k], out[1, k], out[2, k] = _row_forces(k, first, count, nbr, rows, data, alpha, CUBIC)
    return out


def pair_forces(first, count, nbr, rows, data, alpha, kind):
    r"""Pair part of the covector force per unit mass [m/s^2] for each row.

    Row k of the pair list is the particle ``rows[k]`` of ``data``, the
    (n, 10) table of :data:`PAIR_DATA` for all sorted particles (real and
    ghost): position, velocity, volume, h and 1/h, ``pterm`` =
    :math:`h_j^{-4} \phi'_j / \Omega_j = h_j^{-4} g / (2 J_j^2 \Omega_j)`
    [1/(m^2 s^2)] (the kernel gradient is evaluated at unit smoothing length,
    :math:`F(r, h) = h^{-4} F(r/h, 1)` in 2D, so that a pair costs no division
    unless it is approaching), the wave speed ``cs`` = :math:`\sqrt{g d}/J`
    [m/s] and the depth. Artificial viscosity (Monaghan 1992, Annu. Rev. Astron.
    Astrophys. 30:543, eq. 4.2 with depth in place of density):
    :math:`-\sum_j V_j \Pi_{ij} \nabla W(\bar h)`,
    :math:`\Pi_{ij} = -\alpha \bar c \mu_{ij} / \bar d` for approaching pairs,
    :math:`\mu_{ij} = \bar h\, \min(v_{ij} \cdot x_{ij}, 0) / (r^2 + 0.01 \bar h^2)`.

    Every listed pair is evaluated, with no data-dependent branch: pairs
    outside both supports (and the self pair, where :math:`x_{ij} = 0`) add
    exactly 0, and receding pairs have :math:`\mu = 0`. On the 100k-particle
    dam break this costs 4.9 ns per listed pair against 9.2 ns for skipping
    them (mispredicted branches; 1 thread).

    Returns ``(fx, fy, approach)``: with the force, each row's fastest pair
    approach :math:`\max_j (-\mu_{ij})` [m/s] over the pairs within the
    support of :math:`\bar h` with a volume (whatever ``alpha``), for
    :func:`stable_time_step`.
    """
    out = _forces_rows(first, count, nbr, rows, data, alpha, kind)
    return out[0], out[1], out[2]


@jit
def _tangential(fpx, fpy, d, bx, by, bxx, bxy, byy, g):
    """The tangential acceleration of one particle: ``(ax, ay, j2)``."""
    j2 = 1.0 + bx * bx + by * by
    # d_l J / J^3 = (b_k b_kl) / J^4
    fx = fpx + g * d * (bx * bxx + by * bxy) / (j2 * j2) - g * bx
    fy = fpy + g * d * (bx * bxy + by * byy) / (j2 * j2) - g * by
    bf = (bx * fx + by * fy) / j2
    return fx - bx * bf, fy - by * bf, j2


@pjit
def tangential_accelerations(fpx, fpy, depth, bx, by, bxx, bxy, byy, g):
    r"""The tangential acceleration :math:`g^{kl} f_l` [m/s^2], the force's
    part along the surface.

    ``fpx, fpy`` are the pair forces; the bed terms
    :math:`g d\, \partial_l J / J^3 - g\, b_l` of :math:`f_l` are added here. It is
    the horizontal part of the orthogonal projection onto the tangent plane
    of the 3D force :math:`(f_1 + g b_1, f_2 + g b_2, -g)` (the covector force
    without its gravity part, and gravity), the kick of
    :mod:`landlab_sph.surface.motion`.
    """
    n = fpx.shape[0]
    ax = np.empty(n)
    ay = np.empty(n)
    for i in prange(n):
        ax[i], ay[i], _ = _tangential(fpx[i], fpy[i], depth[i], bx[i], by[i], bxx[i], bxy[i], byy[i], g)
    return ax, ay


@pjit
def accelerations(fpx, fpy, depth, bx, by, bxx, bxy, byy, vx, vy, g):
    r"""Acceleration :math:`a^k = g^{kl} f_l - \Gamma^k_{ml} v^m v^l` [m/s^2]:
    :func:`tangential_accelerations` and the normal reaction's part,
    :math:`-\Gamma^k_{ml} v^m v^l = -b_k (v \cdot K v) / J^2` (the sub-step's
    acceleration limit and the pair lists' motion allowance use it; the
    integrator of :mod:`landlab_sph.surface.motion` enforces the constraint
    instead)."""
    n = fpx.shape[0]
    ax = np.empty(n)
    ay = np.empty(n)
    for i in prange(n):
        tx, ty, j2 = _tangential(fpx[i], fpy[i], depth[i], bx[i], by[i], bxx[i], bxy[i], byy[i], g)
        vkv = (vx[i] * (bxx[i] * vx[i] + bxy[i] * vy[i]) + vy[i] * (bxy[i] * vx[i] + byy[i] * vy[i])) / j2
        ax[i] = tx - bx[i] * vkv
        ay[i] = ty - by[i] * vkv
    return ax, ay


def per_particle(value):
    """A per-particle parameter for the compiled loops: ``(array, stride)``,
    a float64 array and 0 for a number (every particle reads element 0),
    the array and 1 for one value per particle."""
    if np.ndim(value) == 0:
        return np.full(1, value, dtype=np.float64), 0
    return np.ascontiguousarray(value, dtype=np.float64), 1


@pjit
def _friction_rows_uniform(vx, vy, depth, bx, by, n_manning, g, dt):
    n = vx.shape[0]
    for i in prange(n):
        bv = bx[i] * vx[i] + by[i] * vy[i]
        speed = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i] + bv * bv)
        dn = depth[i] / math.sqrt(1.0 + bx[i] * bx[i] + by[i] * by[i])
        cf = g * n_manning * n_manning * speed / dn ** (4.0 / 3.0)
        s = 1.0 / (1.0 + cf * dt)
        vx[i] *= s
        vy[i] *= s


@pjit
def _friction_rows(vx, vy, depth, bx, by, n_manning, stride, g, dt):
    n = vx.shape[0]
    for i in prange(n):
        ni = n_manning[i * stride]
        bv = bx[i] * vx[i] + by[i] * vy[i]
        speed = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i] + bv * bv)
        dn = depth[i] / math.sqrt(1.0 + bx[i] * bx[i] + by[i] * by[i])
        cf = g * ni * ni * speed / dn ** (4.0 / 3.0)
        s = 1.0 / (1.0 + cf * dt)
        vx[i] *= s
        vy[i] *= s


def apply_friction(vx, vy, depth, bx, by, n_manning, g, dt):
    r"""Implicit Manning friction over ``dt`` (in place):
    :math:`v \leftarrow v / (1 + c_f\, dt)`, :math:`c_f = g n^2 |V| / d_n^{4/3}`,
    with the surface speed :math:`|V|^2 = |v|^2 + (\nabla b \cdot v)^2` and the
    normal depth :math:`d_n = d / J`.

    ``n_manning`` [s/m^(1/3)] is one number or one value per particle (the
    component gives each particle the n of the node under it); a number 0
    does nothing."""
    if np.ndim(n_manning) == 0:
        if n_manning != 0.0:
            _friction_rows_uniform(vx, vy, depth, bx, by, float(n_manning), g, dt)
        return
    _friction_rows(vx, vy, depth, bx, by, *per_particle(n_manning), g, dt)


@pjit
def _energy_at_particles(vol, vx, vy, b, bx, by, depth, g):
    n = vol.shape[0]
    out = np.empty((3, n))
    for i in prange(n):
        bv = bx[i] * vx[i] + by[i] * vy[i]
        out[0, i] = 0.5 * vol[i] * (vx[i] * vx[i] + vy[i] * vy[i] + bv * bv)
        out[1, i] = g * vol[i] * b[i]
        out[2, i] = 0.5 * g * vol[i] * depth[i] / (1.0 + bx[i] * bx[i] + by[i] * by[i])
    return out


def energy(vol, vx, vy, b, bx, by, depth, g):
    r"""Total mechanical energy per unit water density [m^5/s^2]:
    :math:`\sum_i V_i [\tfrac12 g_{kl} v^k v^l + g b_i + g d_i / (2 J_i^2)]`.

    Returns ``(kinetic, potential, hydrostatic)``.
    """
    parts = _energy_at_particles(vol, vx, vy, b, bx, by, depth, g)
    return float(np.sum(parts[0])), float(np.sum(parts[1])), float(np.sum(parts[2]))


@pjit
def stable_time_step(h, depth, vx, vy, approach, ax, ay, bx, by, kappa, g, cfl, alpha, cell):
    r"""Largest stable step [s]: the minimum over particles of
    :math:`\mathrm{CFL}\, h / (c + \alpha c + \max(|v|, \max_j |\mu_{ij}|))` (waves,
    viscosity, and advection or the closing of pairs, whichever is faster:
    ``approach``, the :math:`\max_j |\mu_{ij}|` of :func:`pair_forces` [m/s],
    the viscous term of the standard SPH step criterion (Monaghan 1992), taken
    whatever alpha: a pair at :math:`r \gg 0.1 \bar h` then closes by at most
    about CFL r per step, so that two particles cannot meet within a sub-step,
    where the depth of the one with the smaller h and its pair force would grow
    many-fold unresolved; the larger of the two terms, not their sum: see
    ``benchmarks/README.md``, wall ghosts and close encounters),
    :math:`\mathrm{CFL}\sqrt{\ell/|a|}` (forces, with
    :math:`\ell = \min(h, \Delta x)`), :math:`\mathrm{CFL}\, \Delta x / |v|`
    (a particle moves less than the grid spacing ``cell``, so that it stays
    within the patches of its curvature bound) and the bed's curvature,
    :math:`\mathrm{CFL} / (\kappa |v| + \sqrt{g \kappa})`, with ``kappa``
    :math:`\kappa` the bound of :func:`landlab_sph.surface.terrain.curvature_bound`
    at the particle [1/m]: along a sub-step the bed's slope changes by at most
    :math:`\kappa |v| \Delta t \le \mathrm{CFL}` (the normal reaction turns the
    velocity by no more), and a trough of curvature :math:`\kappa`, whose
    small oscillations have the angular frequency :math:`\sqrt{g\kappa}`, is
    resolved."""
    n = h.shape[0]
    out = np.empty(n)
    for i in prange(n):
        j2 = 1.0 + bx[i] * bx[i] + by[i] * by[i]
        c = math.sqrt(g * depth[i] / j2)
        speed = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i])
        dt = cfl * h[i] / (c * (1.0 + alpha) + max(speed, approach[i]) + 1e-300)
        acc = math.sqrt(ax[i] * ax[i] + ay[i] * ay[i])
        if acc > 0.0:
            dt = min(dt, cfl * math.sqrt(min(h[i], cell) / acc))
        if speed > 0.0:
            dt = min(dt, cfl * cell / speed)
        if kappa[i] > 0.0:
            dt = min(dt, cfl / (kappa[i] * speed + math.sqrt(g * kappa[i])))
        out[i] = dt
    return out.min() if n > 0 else np.inf


_GAUSS = 0.5 / math.sqrt(3.0)
"""Offset of the 2-point Gauss-Legendre abscissae from a cell's centre, in units of its side."""


@pjit
def cell_means_at_nodes(first, count, nbr, qx, qy, dx, dy, x, y, vol, h, vx, vy, kind):
    r"""SPH fields averaged over the cells of grid nodes [m, m/s].

    The mean over the ``dx`` by ``dy`` cell centred on node q of the depth
    field :math:`d(x) = \sum_j V_j W(|x - x_j|, h_j)`, and the cell's
    volume-weighted mean velocity :math:`\int d\,v / \int d`, by the 2 x 2
    Gauss-Legendre rule (exact for bilinear fields). A point value at the node
    would carry the lattice ripple of the SPH sum (at the default smoothing
    factor 1.5, still water reads 0.32 % low midway between particle rows,
    where the nodes of Ritter's channel sit, and 0.52 % high at the
    particles); over a cell the ripple averages out, and Ritter's dam break
    converges at order 0.8 instead of 0.6 (``tests/test_shallow_water_validation.py``).
    The pair lists are those of the nodes with an allowance of the cell's
    half-diagonal (:func:`landlab_sph.engine.pairlist.query_pairs`), so that they hold
    every particle whose support reaches the cell. Zero where none does.
    """
    n = qx.shape[0]
    depth = np.zeros(n)
    ux = np.zeros(n)
    uy = np.zeros(n)
    ox = _GAUSS * dx
    oy = _GAUSS * dy
    for q in prange(n):
        s = 0.0
        su = 0.0
        sv = 0.0
        for p in range(first[q], first[q] + count[q]):
            j = nbr[p]
            ex = qx[q] - x[j]
            ey = qy[q] - y[j]
            w = 0.0
            for px in (ex - ox, ex + ox):
                for py in (ey - oy, ey + oy):
                    w += kernel_w(kind, math.sqrt(px * px + py * py), h[j], 2)
            w *= 0.25 * vol[j]
            s += w
            su += w * vx[j]
            sv += w * vy[j]
        if s > 0.0:
            depth[q] = s
            ux[q] = su / s
            uy[q] = sv / s
    return depth, ux, uy
