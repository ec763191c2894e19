r"""The bed as a smooth surface z = b(x, y): a bicubic interpolant of a raster.

The grid's node elevations are interpolated patch by patch (a patch is the
rectangle between four nodes) by bicubic Hermite polynomials. Their nodal
slopes are those of the tensor-product cubic spline (not-a-knot ends), limited
as Fritsch & Carlson (1980) so that the surface never overshoots the data
(:func:`_diff`): on smooth beds the surface is the C2 spline -- slope and
curvature continuous -- and at cliffs and steps of a DEM it is a C1 surface
without the spline's ringing (which would otherwise raise a dam above every
drop); there the Hessian jumps at the limited nodes (a cliff's rim and foot),
which the integrator of :mod:`landlab_sph.surface.motion` does not need (it
uses b and its gradient only). Planes are exact, and so is a
paraboloid whose vertex is a node. The 16 coefficients of every patch are computed
once per bed by compiled loops (:func:`bicubic_coefficients`, ~1 ms for
100 x 100 nodes, so that a bed that erodes can be re-fitted every step);
sampling at particles is a numba hot path (:func:`sample_bed`). The
largest curvature of the bed around each patch (:func:`curvature_bound`)
bounds the sub-step of particles moving over it.

From :math:`\nabla b` and the Hessian :math:`K = \nabla\nabla b` follow the
geometry of the surface used by the 2D model: metric
:math:`g_{kl} = \delta_{kl} + b_k b_l`, :math:`J = \sqrt{1 + |\nabla b|^2}`,
inverse metric :math:`g^{kl} = \delta_{kl} - b_k b_l / J^2` and Christoffel
symbols :math:`\Gamma^k_{ml} = b_k b_{ml} / J^2`.

>>> import numpy as np
>>> x = np.arange(5.0); y = np.arange(4.0)
>>> z = 0.5 * x[None, :] ** 2 + 0.0 * y[:, None]        # b = x^2 / 2
>>> coef = bicubic_coefficients(z, 1.0, 1.0)
>>> geom = sample_bed(np.array([1.3]), np.array([2.2]), coef, 0.0, 0.0, 1.0, 1.0)
>>> [round(float(g[0]), 12) for g in geom]            # b, bx, by, bxx, bxy, byy
[0.845, 1.3, 0.0, 1.0, 0.0, 0.0]
"""

import math

import numpy as np

from landlab_sph.engine._numba import jit, pjit, prange
from landlab_sph.engine.nodes import OPEN

__all__ = ["bicubic_coefficients", "sample_bed", "bed_at", "fill_solid", "curvature_bound", "curvature_at",
           "seeding_lattice"]

# Hermite basis: p(s) = [1 s s^2 s^3] . M . [p0, p1, p0', p1']
_M = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-3.0, 3.0, -2.0, -1.0], [2.0, -2.0, 1.0, 1.0]])


@jit
def _limited_slopes_of_rows(z, h):
    """Node slopes along each row of ``z`` (uniform spacing h, >= 3 nodes):
    those of the not-a-knot cubic spline through the row (the system
    ``scipy.interpolate.CubicSpline`` solves, here by the Thomas algorithm),
    then limited as :func:`_diff` says."""
    rows, n = z.shape
    out = np.empty((rows, n))
    sec = np.empty(n - 1)
    cp = np.empty(n)
    dp = np.empty(n)
    for j in range(rows):
        for i in range(n - 1):
            sec[i] = (z[j, i + 1] - z[j, i]) / h
        s = out[j]
        if n == 3:  # not-a-knot through three nodes: the parabola
            s[1] = 0.5 * (sec[0] + sec[1])
            s[0] = 2.0 * sec[0] - s[1]
            s[2] = 2.0 * sec[1] - s[1]
        else:
            # rows: s0 + 2 s1 = (5 m0 + m1) / 2; s(i-1) + 4 s(i) + s(i+1) = 3 (m(i-1) + m(i));
            # 2 s(n-2) + s(n-1) = (m(n-3) + 5 m(n-2)) / 2
            cp[0] = 2.0
            dp[0] = 0.5 * (5.0 * sec[0] + sec[1])
            for i in range(1, n - 1):
                denom = 4.0 - cp[i - 1]
                cp[i] = 1.0 / denom
                dp[i] = (3.0 * (sec[i - 1] + sec[i]) - dp[i - 1]) / denom
            denom = 1.0 - 2.0 * cp[n - 2]
            dp[n - 1] = (0.5 * (sec[n - 3] + 5.0 * sec[n - 2]) - 2.0 * dp[n - 2]) / denom
            s[n - 1] = dp[n - 1]
            for i in range(n - 2, -1, -1):
                s[i] = dp[i] - cp[i] * s[i + 1]
        for i in range(n):
            left = sec[max(i - 1, 0)]  # the end nodes see their one secant twice
            right = sec[min(i, n - 2)]
            m = s[i]
            if left * right > 0.0 and m * left <= 0.0:
                m = 0.0
            bound = 3.0 * min(abs(left), abs(right))
            s[i] = math.copysign(min(abs(m), bound), m)
    return out


def _diff(z, spacing, axis):
    """Node slopes along ``axis``: the interpolating cubic spline's, limited
    after Fritsch & Carlson (1980) so that the interpolant does not overshoot.

    Every slope is at most three times the smaller of its two neighbouring
    secants in size, and where both secants have one sign it has that sign too:
    in a monotone stretch the interpolant is then monotone, next to a plateau
    or at a cliff's rim it is flat (no dam above a drop), and at a smooth
    extremum the spline's slope is kept (the limiter is inactive on smooth data
    except where a secant nearly vanishes).
    """
    z = np.asarray(z, dtype=np.float64)
    n = z.shape[axis]
    if n == 2:
        d = np.diff(z, axis=axis) / spacing
        return np.concatenate([d, d], axis=axis)
    if axis == 1:
        return _limited_slopes_of_rows(np.ascontiguousarray(z), float(spacing))
    return _limited_slopes_of_rows(np.ascontiguousarray(z.T), float(spacing)).T


def fill_solid(z, solid, linear_rings=2):
    """Elevations for solid (wall) nodes that keep the interpolant smooth.

    Wall nodes hold no water, but the spline passes through them, so their
    elevations (often a NODATA value) shape the bed next to the wall. They are
    filled ring by ring from the open nodes: the first ``linear_rings`` rings by
    linear extrapolation along the grid axes (mean of ``2 z[n+d] - z[n+2d]``
    over the directions with two known nodes; a plane stays a plane), farther
    rings with the mean of their known neighbours.

    Parameters
    ----------
    z : ndarray, shape (ny, nx)
        Node elevations [m]; values at solid nodes are ignored.
    solid : ndarray of bool, shape (ny, nx)
        The wall nodes.

    Returns
    -------
    ndarray, shape (ny, nx)
        A copy of ``z`` with the solid nodes filled (unchanged if all or none
        are solid).
    """
    z = np.array(z, dtype=np.float64)
    known = ~np.asarray(solid, dtype=bool)
    if known.all() or not known.any():
        return z
    return _fill_rings(z, known, linear_rings)


@jit
def _fill_rings(z, known, linear_rings):
    """The ring-by-ring fill of :func:`fill_solid` (``z`` is filled in place)."""
    ny, nx = z.shape
    known = known.copy()
    total = np.empty((ny, nx))
    count = np.empty((ny, nx), dtype=np.int64)
    ring = 0
    while not known.all():
        for j in range(ny):
            for i in range(nx):
                t = 0.0
                c = 0
                if not known[j, i]:
                    for axis in range(2):
                        for step in (1, -1):
                            j1, i1 = (j + step, i) if axis == 0 else (j, i + step)
                            j2, i2 = (j + 2 * step, i) if axis == 0 else (j, i + 2 * step)
                            if not (0 <= j1 < ny and 0 <= i1 < nx and known[j1, i1]):
                                continue
                            c += 1
                            if ring < linear_rings and 0 <= j2 < ny and 0 <= i2 < nx and known[j2, i2]:
                                t += 2.0 * z[j1, i1] - z[j2, i2]
                            else:
                                t += z[j1, i1]
                total[j, i] = t
                count[j, i] = c
        for j in range(ny):
            for i in range(nx):
                if not known[j, i] and count[j, i] > 0:
                    z[j, i] = total[j, i] / count[j, i]
                    known[j, i] = True
        ring += 1
    return z


def bicubic_coefficients(z, dx, dy):
    """Coefficients of the C2 bicubic spline interpolant of a raster.

    Parameters
    ----------
    z : ndarray, shape (ny, nx)
        Node elevations [m], rows along y, at least 2 x 2 nodes.
    dx, dy : float
        Node spacing [m].

    Returns
    -------
    ndarray, shape (ny - 1, nx - 1, 4, 4)
        ``coef[j, i, p, q]`` multiplies :math:`s^p t^q` on the patch between
        nodes (i, j) and (i + 1, j + 1), with s, t in [0, 1] the local
        coordinates along x and y.
    """
    z = np.asarray(z, dtype=np.float64)
    if z.ndim != 2 or min(z.shape) < 2:
        raise ValueError(f"z: expected a (ny, nx) raster with at least 2 x 2 nodes, got {z.shape}")
    zx = _diff(z, dx, 1) * dx
    zy = _diff(z, dy, 0) * dy
    zxy = _diff(_diff(z, dx, 1), dy, 0) * dx * dy
    return _patch_coefficients(z, zx, zy, zxy, _M)


@jit
def _patch_coefficients(z, zx, zy, zxy, m):
    """``coef[j, i] = M F M^T`` with the Hermite data of patch (i, j):
    ``F[a, b]``, a in (f(0), f(1), f_s(0), f_s(1)) along s and b the same along t."""
    ny, nx = z.shape
    coef = np.empty((ny - 1, nx - 1, 4, 4))
    f = np.empty((4, 4))
    t = np.empty((4, 4))
    for j in range(ny - 1):
        for i in range(nx - 1):
            for a in range(2):
                for b in range(2):
                    f[a, b] = z[j + b, i + a]
                    f[a, 2 + b] = zy[j + b, i + a]
                    f[2 + a, b] = zx[j + b, i + a]
                    f[2 + a, 2 + b] = zxy[j + b, i + a]
            for p in range(4):
                for b in range(4):
                    acc = 0.0
                    for a in range(4):
                        acc += m[p, a] * f[a, b]
                    t[p, b] = acc
            for p in range(4):
                for q in range(4):
                    acc = 0.0
                    for b in range(4):
                        acc += t[p, b] * m[q, b]
                    coef[j, i, p, q] = acc
    return coef


@jit
def _patch_at(x, y, ny, nx, x0, y0, dx, dy):
    """The patch (j, i) holding (x, y) (the nearest edge patch outside the
    grid) and the local coordinates (s, t) in it."""
    fi = (x - x0) / dx
    fj = (y - y0) / dy
    i = min(max(int(np.floor(fi)), 0), nx - 1)
    j = min(max(int(np.floor(fj)), 0), ny - 1)
    return j, i, fi - i, fj - j


@jit
def _patch_geometry(c, s, t, dx, dy):
    """``(b, bx, by, bxx, bxy, byy)`` of the patch polynomial ``c`` at local (s, t)."""
    b = 0.0
    bs = 0.0
    bt = 0.0
    bss = 0.0
    bst = 0.0
    btt = 0.0
    for p in range(4):
        # polynomial in t of row p and its first two t-derivatives
        q0 = c[p, 0] + t * (c[p, 1] + t * (c[p, 2] + t * c[p, 3]))
        q1 = c[p, 1] + t * (2.0 * c[p, 2] + t * 3.0 * c[p, 3])
        q2 = 2.0 * c[p, 2] + 6.0 * t * c[p, 3]
        s0 = s**p
        s1 = p * s ** (p - 1) if p >= 1 else 0.0
        s2 = p * (p - 1) * s ** (p - 2) if p >= 2 else 0.0
        b += s0 * q0
        bt += s0 * q1
        btt += s0 * q2
        bs += s1 * q0
        bst += s1 * q1
        bss += s2 * q0
    return b, bs / dx, bt / dy, bss / (dx * dx), bst / (dx * dy), btt / (dy * dy)


@jit
def bed_at(x, y, coef, x0, y0, dx, dy):
    """Bed elevation, gradient and Hessian at one point.

    Returns ``(b, bx, by, bxx, bxy, byy)`` [m, -, -, 1/m, 1/m, 1/m]. Points
    outside the grid use the nearest edge patch's polynomial.
    """
    j, i, s, t = _patch_at(x, y, coef.shape[0], coef.shape[1], x0, y0, dx, dy)
    return _patch_geometry(coef[j, i], s, t, dx, dy)


_CURVATURE_SAMPLES = 5
"""Points per side of the lattice on which :func:`curvature_bound` samples a patch."""


@jit
def curvature_bound(coef, dx, dy):
    r"""The largest curvature of the bed around each patch [1/m].

    ``out[j, i]`` is the largest spectral norm :math:`\|K\|_2 = |\operatorname{tr} K|/2
    + \sqrt{(b_{xx} - b_{yy})^2/4 + b_{xy}^2}` of the Hessian :math:`K` over
    patch (j, i) and its eight neighbours (each sampled on a 5 x 5 lattice
    that includes its edges; :math:`b_{xx}` is linear along x in a patch and
    :math:`b_{yy}` along y, so their extremes along those directions are
    sampled exactly). A particle that moves less than one node spacing in a
    sub-step stays within the nine patches, so that the bound holds along
    its whole path; a flat or planar bed gives 0.

    The lattice values are those of :func:`bed_at` (to round-off), evaluated
    separably: each second derivative of a patch is a polynomial
    :math:`\sum_{pq} A_{pq} s^p t^q`, summed first over p at the lattice's five
    s, then over q at its five t (about 20 times fewer operations than
    evaluating the patch at each point: the bound is re-computed at every re-fit
    of an eroding bed).
    """
    ny, nx = coef.shape[0], coef.shape[1]
    m = _CURVATURE_SAMPLES
    power = np.empty((m, 4))  # lattice coordinate ** p
    for a in range(m):
        u = a / (m - 1)
        power[a, 0] = 1.0
        for p in range(1, 4):
            power[a, p] = power[a, p - 1] * u
    sxx, sxy, syy = 1.0 / (dx * dx), 1.0 / (dx * dy), 1.0 / (dy * dy)
    hxx = np.empty((m, 4))  # sum over p of b_ss's coefficients times s^p, per lattice s and power of t
    hxy = np.empty((m, 3))
    hyy = np.empty((m, 2))
    own = np.zeros((ny, nx))
    for j in range(ny):
        for i in range(nx):
            c = coef[j, i]
            for a in range(m):
                for q in range(4):  # b_ss = sum_{p>=2} p (p-1) c[p, q] s^(p-2) t^q
                    hxx[a, q] = (2.0 * c[2, q] + 6.0 * c[3, q] * power[a, 1]) * sxx
                for q in range(3):  # b_st = sum_{p,q>=1} p q c[p, q] s^(p-1) t^(q-1)
                    hxy[a, q] = (q + 1.0) * (c[1, q + 1] + 2.0 * c[2, q + 1] * power[a, 1]
                                             + 3.0 * c[3, q + 1] * power[a, 2]) * sxy
                for q in range(2):  # b_tt = sum_{q>=2} q (q-1) c[p, q] s^p t^(q-2)
                    acc = 0.0
                    for p in range(4):
                        acc += c[p, q + 2] * power[a, p]
                    hyy[a, q] = (2.0 + 4.0 * q) * acc * syy
            worst = 0.0
            for a in range(m):
                for b in range(m):
                    bxx = hxx[a, 0] + hxx[a, 1] * power[b, 1] + hxx[a, 2] * power[b, 2] + hxx[a, 3] * power[b, 3]
                    bxy = hxy[a, 0] + hxy[a, 1] * power[b, 1] + hxy[a, 2] * power[b, 2]
                    byy = hyy[a, 0] + hyy[a, 1] * power[b, 1]
                    norm = 0.5 * abs(bxx + byy) + math.sqrt(0.25 * (bxx - byy) ** 2 + bxy * bxy)
                    worst = max(worst, norm)
            own[j, i] = worst
    out = np.zeros((ny, nx))
    for j in range(ny):
        for i in range(nx):
            worst = 0.0
            for jj in range(max(j - 1, 0), min(j + 2, ny)):
                for ii in range(max(i - 1, 0), min(i + 2, nx)):
                    worst = max(worst, own[jj, ii])
            out[j, i] = worst
    return out


@pjit
def curvature_at(x, y, bound, x0, y0, dx, dy):
    """:func:`curvature_bound` ``bound`` at the patches holding the points (x, y) [1/m]."""
    n = x.shape[0]
    out = np.empty(n)
    for k in prange(n):
        j, i, _, _ = _patch_at(x[k], y[k], bound.shape[0], bound.shape[1], x0, y0, dx, dy)
        out[k] = bound[j, i]
    return out


@pjit
def sample_bed(x, y, coef, x0, y0, dx, dy):
    """:func:`bed_at` for arrays of points; returns six arrays."""
    n = x.shape[0]
    b = np.empty(n)
    bx = np.empty(n)
    by = np.empty(n)
    bxx = np.empty(n)
    bxy = np.empty(n)
    byy = np.empty(n)
    for k in prange(n):
        b[k], bx[k], by[k], bxx[k], bxy[k], byy[k] = bed_at(x[k], y[k], coef, x0, y0, dx, dy)
    return b, bx, by, bxx, bxy, byy


def seeding_lattice(depth, node_kind, x0, y0, dx, dy, s):
    """Water of the node depths ``depth`` [m] as particles on a square lattice of
    spacing ``s`` [m], aligned with the cell faces of the raster (node kinds
    ``node_kind``, lower-left node ``x0, y0`` [m], spacing ``dx, dy`` [m]): the
    points ``x, y`` [m] over the wet OPEN cells and the ``volume`` [m^3] of
    water in each one's lattice cell, ``depth * s**2``."""
    ny, nx = node_kind.shape
    xs = np.arange(x0 - 0.5 * dx + 0.5 * s, x0 + (nx - 0.5) * dx, s)
    ys = np.arange(y0 - 0.5 * dy + 0.5 * s, y0 + (ny - 0.5) * dy, s)
    px, py = (a.ravel() for a in np.meshgrid(xs, ys))
    ii = np.floor((px - x0) / dx + 0.5).astype(int)
    jj = np.floor((py - y0) / dy + 0.5).astype(int)
    node = jj * nx + ii
    d = depth[node]
    keep = (d > 0.0) & (node_kind.ravel()[node] == OPEN)
    return px[keep], py[keep], d[keep] * s * s
