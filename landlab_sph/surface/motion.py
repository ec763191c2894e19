r"""Time integration of particles held on the bed surface z = b(x, y).

A particle's state is its horizontal position :math:`x^k` and velocity
:math:`v^k`; in 3D it sits at :math:`X = (x, b(x))` and moves with
:math:`U = (v, b_k v^k)`, tangent to the surface, whose normal is
:math:`N = (-b_x, -b_y, 1)`. Per unit mass it is pushed by the 3D force
:math:`F = (f_1, f_2, -g)` (:math:`f_l` the covector force of
:mod:`landlab_sph.surface.swe`) and by the bed's normal reaction, which keeps
it on the surface. The kinetic energy :math:`\tfrac12 |U|^2 = \tfrac12 g_{kl}
v^k v^l` is then separable in the 3D coordinates, and one sub-step is RATTLE
(Andersen 1983, J. Comput. Phys. 52:24), the Stormer-Verlet leapfrog of a
holonomically constrained system, written with the tangential part
:math:`P F` of the force (:func:`landlab_sph.surface.swe.tangential_accelerations`):

1. kick: :math:`U' = U_n + \tfrac{\Delta t}{2} P_n F_n` (tangent at :math:`x_n`);
2. drift onto the bed (:func:`drift_onto_bed`):
   :math:`X_{n+1} = X_n + \Delta t\, U' - \mu N_n` with the multiplier
   :math:`\mu` that puts :math:`X_{n+1}` on the surface; the half-step
   velocity is the chord :math:`U_{n+1/2} = (X_{n+1} - X_n) / \Delta t`;
3. forces at :math:`x_{n+1}`;
4. kick: :math:`U_{n+1} = P_{n+1} U_{n+1/2} + \tfrac{\Delta t}{2} P_{n+1} F_{n+1}`,
   :math:`P_{n+1}` the orthogonal projection onto the tangent plane at
   :math:`x_{n+1}` (:func:`onto_tangent_plane`, done by :func:`drift_onto_bed`).

The normal reaction (in the coordinate equations, the Christoffel term
:math:`-\Gamma^k_{ml} v^m v^l` and part of :math:`g^{kl}`) is what steps 2
and 4 do: the scheme is second order, time-reversible and symplectic on the
constraint manifold (Leimkuhler & Skeel 1994, J. Comput. Phys. 112:117), so a
frictionless particle's energy error stays bounded, of the order of the
square of the slope change along a sub-step, :math:`(\|K\| |v| \Delta t)^2`
(with a curvature limit on the sub-step, :func:`landlab_sph.surface.swe.stable_time_step`),
instead of growing. It uses b and :math:`\nabla b` only, not the Hessian, so
the bed need only be C1: the Hessian's jumps at the limited nodes of
:mod:`landlab_sph.surface.terrain` (a cliff's rim and foot) cost no order. On a
plane it is exact for a constant force.
"""

import numpy as np

from landlab_sph.engine._numba import jit, pjit, prange
from landlab_sph.surface.forces import GEOMETRY
from landlab_sph.surface.swe import apply_friction, tangential_accelerations
from landlab_sph.surface.terrain import _patch_at, _patch_geometry, sample_bed
from landlab_sph.surface.walls import keep_out_of_walls

__all__ = ["drift_onto_bed", "onto_tangent_plane", "EnergyGuard", "ENERGY_GUARD"]

_NEWTON_STEPS = 20
"""Most Newton steps of :func:`drift_onto_bed` (it takes 0 on a flat bed or a
plane, 1-3 on a curved one)."""

_NEWTON_TOLERANCE = 1e-13
"""Residual of :func:`drift_onto_bed` [m], relative to 1 m + |z|: the bed is
reached to a few hundred times the round-off of its elevation."""


@jit
def _onto_bed(xs, ys, zs, bxn, byn, coef, x0, y0, dx, dy):
    """Newton's iteration for :math:`\\mu` of :func:`drift_onto_bed` at one
    particle: ``(mu, b, bx, by, bxx, bxy, byy, ok)`` with the geometry at
    the point reached."""
    ny, nx = coef.shape[0], coef.shape[1]
    tol = _NEWTON_TOLERANCE * (1.0 + abs(zs))
    mu = 0.0
    ok = False
    b = bx = by = bxx = bxy = byy = 0.0
    for _ in range(_NEWTON_STEPS + 1):
        j, i, s, t = _patch_at(xs + mu * bxn, ys + mu * byn, ny, nx, x0, y0, dx, dy)
        b, bx, by, bxx, bxy, byy = _patch_geometry(coef[j, i], s, t, dx, dy)
        phi = zs - mu - b
        if abs(phi) <= tol:
            ok = True
            break
        slope = -1.0 - (bx * bxn + by * byn)  # d phi / d mu
        if not slope < 0.0:  # the normal line meets the bed at a grazing angle
            break
        mu -= phi / slope
    return mu, b, bx, by, bxx, bxy, byy, ok


@pjit
def drift_onto_bed(x, y, vx, vy, b, bx, by, bxx, bxy, byy, coef, x0, y0, dx, dy, dt):
    r"""The drift of RATTLE (step 2 of the module's scheme) for every particle, in place.

    From :math:`X_n = (x, y, b)` with the tangent velocity
    :math:`U' = (v_x, v_y, b_x v_x + b_y v_y)` (gradient ``bx, by`` at
    :math:`x_n`), the free flight :math:`X^* = X_n + \Delta t\, U'` is moved
    along the normal :math:`N_n = (-b_x, -b_y, 1)` onto the bed,
    :math:`X = X^* - \mu N_n`, with :math:`\mu` the root of
    :math:`\varphi(\mu) = z^* - \mu - b(x^* + \mu\, \partial_x b_n, y^* + \mu\, \partial_y b_n)`
    found by Newton's method from 0 (exact at once on a plane; on a bed whose
    slope changes by less than 2 along the step, :math:`\varphi' = -1 - \nabla b
    \cdot \nabla b_n < 0`, so the root is unique). ``coef`` is the bicubic bed of
    :func:`landlab_sph.surface.terrain.bicubic_coefficients`.

    On return ``x, y`` [m] are the new positions, ``vx, vy`` [m/s] the
    chord velocity :math:`U_{n+1/2} = U' - (\mu / \Delta t) N_n` projected onto
    the tangent plane at the new position (:func:`onto_tangent_plane`; the
    projection of step 4, done here where the bed's gradient there is known)
    and ``b, bx, by, bxx, bxy, byy`` the bed at the new positions (as
    :func:`landlab_sph.surface.terrain.sample_bed`). Returns the number of
    particles for which Newton's method did not converge.
    """
    n = x.shape[0]
    bad = np.zeros(n, dtype=np.int64)
    for p in prange(n):
        bxn = bx[p]
        byn = by[p]
        xs = x[p] + dt * vx[p]
        ys = y[p] + dt * vy[p]
        wz = bxn * vx[p] + byn * vy[p]
        zs = b[p] + dt * wz
        mu, b[p], gx, gy, bxx[p], bxy[p], byy[p], ok = _onto_bed(xs, ys, zs, bxn, byn, coef, x0, y0, dx, dy)
        rate = mu / dt
        x[p] = xs + mu * bxn
        y[p] = ys + mu * byn
        ux, uy, uz = vx[p] + rate * bxn, vy[p] + rate * byn, wz - rate  # the chord
        s = (uz - gx * ux - gy * uy) / (1.0 + gx * gx + gy * gy)
        vx[p] = ux + s * gx
        vy[p] = uy + s * gy
        bx[p] = gx
        by[p] = gy
        bad[p] = 0 if ok else 1
    return bad.sum()


@pjit
def onto_tangent_plane(vx, vy, vz, bx, by):
    r"""The horizontal part of the orthogonal projection of the 3D velocity
    :math:`(v_x, v_y, v_z)` onto the bed's tangent plane (gradient ``bx, by``)
    [m/s]: :math:`v + s \nabla b` with :math:`s = (v_z - \nabla b \cdot v) / J^2`,
    :math:`J^2 = 1 + |\nabla b|^2`. The 3D speed never grows by it."""
    n = vx.shape[0]
    ux = np.empty(n)
    uy = np.empty(n)
    for p in prange(n):
        s = (vz[p] - bx[p] * vx[p] - by[p] * vy[p]) / (1.0 + bx[p] * bx[p] + by[p] * by[p])
        ux[p] = vx[p] + s * bx[p]
        uy[p] = vy[p] + s * by[p]
    return ux, uy


ENERGY_GUARD = 0.5
r"""Fraction of :class:`EnergyGuard` used by ShallowWaterSPH [-]: half the
energy in motion, well above the integrator's error (of the order of
:math:`(\kappa |v| \Delta t)^2 / 8 \le \mathrm{CFL}^2 / 8` of the kinetic
energy per slope break crossed) and the gain where a wall ends inside the
water (its mirror particles appear and vanish as particles pass the end,
:mod:`landlab_sph.surface.walls`)."""


class EnergyGuard:
    r"""Stops an integration that creates energy.

    Over the sub-steps of one step, the changes of the total energy
    :math:`E` (kinetic, potential and hydrostatic, per unit water density
    [m^5/s^2]) of the sub-steps with no source of energy are summed,
    :math:`G = \sum (E_{n+1} - E_n)`. Friction and viscosity only take energy
    away and the integrator conserves it to its order, so that :math:`G`
    exceeds round-off only by that error, a small fraction of the energy in
    motion. :meth:`check` raises ``FloatingPointError`` when
    :math:`G > f\, S`, with :math:`S` the largest kinetic plus hydrostatic
    energy seen in the step (the energy that moves: the potential energy has
    an arbitrary datum) and ``fraction`` :math:`f`; an unstable integration
    feeds its own kinetic energy, so that its :math:`G / S` tends to 1.

    Sub-steps in which energy entered or left by other means (particles
    leaving at outlets, a bed change) are left out of the sum; water born at
    the start of a step is part of the energy :meth:`restart` is first given.
    """

    def __init__(self, fraction):
        self.fraction = float(fraction)
        self.started = False
        self.gained = 0.0
        self.scale = 0.0
        self._last = 0.0

    def restart(self, kinetic, potential, hydrostatic):
        """The energy parts [m^5/s^2] now, the reference of the next
        sub-step: before the first, and after a change of the particles
        between sub-steps that is no gain (a split or a merge)."""
        self.started = True
        self._last = kinetic + potential + hydrostatic
        self.scale = max(self.scale, kinetic + hydrostatic)

    def check(self, kinetic, potential, hydrostatic, source=False):
        """The energy parts [m^5/s^2] after a sub-step; ``source``: whether
        energy entered or left in it other than by the forces."""
        total = kinetic + potential + hydrostatic
        if not source:
            self.gained += total - self._last
        self._last = total
        self.scale = max(self.scale, kinetic + hydrostatic)
        if self.gained > self.fraction * self.scale:
            raise FloatingPointError(
                f"the energy grew by {self.gained:.6g} m^5/s^2 ({self.gained / self.scale:.3g} of the kinetic "
                f"and hydrostatic energy, {self.scale:.6g} m^5/s^2) in sub-steps with no source of energy, "
                f"more than the guard's {self.fraction:g}: the integration is unstable"
            )


def half_kick(store, n_manning, g, dt):
    r"""Steps 1 and 4 of the sub-step ``dt`` [s], in place on a particle store:
    :math:`v \leftarrow v + \tfrac{\Delta t}{2} P F` with the store's forces and
    bed (:func:`landlab_sph.surface.swe.tangential_accelerations`), then Manning
    friction of roughness ``n_manning`` [s/m^(1/3)] over :math:`\Delta t / 2`,
    implicit (:func:`landlab_sph.surface.swe.apply_friction`); ``g`` [m/s^2]."""
    st = store
    ax, ay = tangential_accelerations(st["fx"], st["fy"], st["depth"], st["bx"], st["by"], st["bxx"], st["bxy"],
                                      st["byy"], g)
    st["vx"] = st["vx"] + 0.5 * dt * ax
    st["vy"] = st["vy"] + 0.5 * dt * ay
    apply_friction(st["vx"], st["vy"], st["depth"], st["bx"], st["by"], n_manning, g, 0.5 * dt)


def drift_within_walls(store, coef, node_kind, x0, y0, dx, dy, dt, g):
    """Step 2 of the sub-step ``dt`` [s], in place on a particle store: the drift
    onto the bed of bicubic coefficients ``coef`` (:func:`drift_onto_bed`), then
    the particles that crossed into a wall reflected within the bed's tangent
    plane (:func:`landlab_sph.surface.walls.keep_out_of_walls`, ``node_kind`` on
    the raster of lower-left node ``x0, y0`` [m] and spacing ``dx, dy`` [m]),
    and the bed sampled again under them.

    Raises
    ------
    FloatingPointError
        If a position is not finite or a drift did not end on the bed.
    """
    st = store
    x_old, y_old = st["x"].copy(), st["y"].copy()
    off_bed = drift_onto_bed(st["x"], st["y"], st["vx"], st["vy"], *(st[name] for name in GEOMETRY),
                             coef, x0, y0, dx, dy, dt)
    if not (np.all(np.isfinite(st["x"])) and np.all(np.isfinite(st["y"]))):
        raise FloatingPointError("non-finite particle position")
    if off_bed:
        raise FloatingPointError(f"the drift of {off_bed} particle(s) did not end on the bed")
    bounced = np.flatnonzero(keep_out_of_walls(x_old, y_old, st["x"], st["y"], st["vx"], st["vy"],
                                               node_kind, x0, y0, dx, dy, coef, dt, g))
    if bounced.size:
        geom = sample_bed(st["x"][bounced], st["y"][bounced], coef, x0, y0, dx, dy)
        for name, a in zip(GEOMETRY, geom):
            st[name][bounced] = a
