r"""Walls and outlets on a raster of node cells.

Every node owns the ``dx`` by ``dy`` square centred on it. The squares of CLOSED
nodes are solid: their faces are axis-aligned walls. The squares of open
boundary nodes (FIXED_VALUE, FIXED_GRADIENT) are outlets: a particle that enters
one leaves the model. Anything beyond the outer squares is outside the grid and
also leaves.

Walls act through

* mirror (ghost) particles: a particle within its search radius of a wall face
  is reflected across it (:func:`mirror_ghosts`); at a concave corner, where both
  the x and the y face are walls, also across both. Between two parallel faces
  closer than the radius (a narrow channel) the images are reflected again
  (images of images), so that the kernel sum is complete there too. Ghosts take part in the SPH
  sums as neighbours, which restores the kernel's support next to the wall (no
  depth deficit, no pull into the wall) and makes the wall pressure exactly
  normal to it. A ghost is a neighbour only of particles that have the image
  of the inverse map themselves (:func:`ghost_transforms`; the pair lists of
  :mod:`landlab_sph.surface.swe_pairs`), so that every ghost pair has its
  reaction: at the end of a finite wall (a convex corner) one-sided ghost
  pairs did work (frictionless water on a flat bed gained 47 % in 3 s);
* reflection on contact (:func:`keep_out_of_walls`): a particle whose drift ends
  inside a solid square is reflected back across the face it crossed, with its
  velocity reflected in the bed's tangent plane across the wall (elastic: the
  surface speed is kept, and the bed's pull over the sub-step is shared
  between before and after the bounce); if no single or double reflection lands in an open
  square, it goes back to where it was with zero velocity. No particle is ever
  inside a wall.

The ``kind`` raster (ny, nx) int8 of node kinds is built by
:func:`landlab_sph.engine.nodes.classify_nodes`.
"""

import math

import numpy as np
from scipy import ndimage

from landlab_sph.engine._numba import jit, pjit, prange
from landlab_sph.engine.nodes import OPEN, OUTLET, OUTSIDE, WALL
from landlab_sph.engine.nodes import cell_of as _node
from landlab_sph.surface.terrain import bed_at

__all__ = [
    "mirror_ghosts",
    "ghost_transforms",
    "ghost_radius",
    "wall_clearance",
    "keep_out_of_walls",
    "reflect_velocity",
    "node_kind_at",
    "node_kinds_at",
    "inverse_key",
]



@jit
def node_kind_at(x, y, kind, x0, y0, dx, dy):
    """Kind of the node square that contains (x, y); OUTSIDE beyond the grid."""
    i, j = _node(x, y, x0, y0, dx, dy)
    if i < 0 or j < 0 or i >= kind.shape[1] or j >= kind.shape[0]:
        return OUTSIDE
    return kind[j, i]


@jit
def _wall_face(x, y, radius, kind, x0, y0, dx, dy, axis, step):
    """Nearest wall face within ``radius`` along ``axis`` (0: x, 1: y) in the
    direction ``step`` (-1 or +1); NaN if there is none."""
    i, j = _node(x, y, x0, y0, dx, dy)
    ny, nx = kind.shape
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return np.nan
    here, size, origin, pos, n = (i, dx, x0, x, nx) if axis == 0 else (j, dy, y0, y, ny)
    reach = int(math.ceil(radius / size)) + 1
    k = here + step
    while 0 <= k < n and abs(k - here) <= reach:
        face = origin + (k - 0.5 * step) * size
        if abs(face - pos) >= radius:
            break
        if (kind[j, k] if axis == 0 else kind[k, i]) == WALL:
            return face
        k += step
    return np.nan


_MAX_IMAGES = 8
"""Most images of a particle along one axis (a channel far narrower than a
particle's radius needs more; beyond them the kernel sum falls short)."""


@jit
def _axis_images(pos, radius, lo, hi, images, flipped):
    """Mirror images of a coordinate between the wall faces ``lo`` < pos <
    ``hi`` (NaN: no face within ``radius``) whose distance beyond their face
    is below ``radius``: the reflection across each face and, between two
    faces W apart, the images of images (method of images for two parallel
    mirrors: pos + 2kW, reflections + 2kW). Writes them, with whether each
    is reflected (an odd number of reflections), and returns their count."""
    if np.isnan(lo) and np.isnan(hi):
        return 0
    if np.isnan(lo) or np.isnan(hi):  # one face: one image
        face = hi if np.isnan(lo) else lo
        images[0] = 2.0 * face - pos
        flipped[0] = True
        return 1
    width = hi - lo
    n = 0
    for side in (-1, 1):  # beyond lo, then beyond hi
        face, near, far = (lo, pos - lo, hi - pos) if side < 0 else (hi, hi - pos, pos - lo)
        for k in range(_MAX_IMAGES):
            # beyond a face the images alternate: reflected ones at near + k W
            # (k even), translated ones (pos -/+ 2W, 4W...) at far + k W (k odd)
            depth = (near if k % 2 == 0 else far) + k * width
            if depth >= radius:
                break
            images[n] = face + side * depth
            flipped[n] = k % 2 == 0
            n += 1
    return n


def wall_clearance(kind):
    """For each node of the ``kind`` raster, the distance in nodes (the larger
    of the x and y index differences) to the nearest WALL node; ``max(shape)``
    where there is none. A particle in the square of node (j, i) has no wall
    face within ``(clearance[j, i] - 1) * min(dx, dy)`` along either axis."""
    walls = kind == WALL
    if not walls.any():
        return np.full(kind.shape, max(kind.shape), dtype=np.int64)
    return ndimage.distance_transform_cdt(~walls, metric="chessboard").astype(np.int64)


@jit
def _ghosts_of(x, y, radius, kind, clear, x0, y0, dx, dy, gx, gy, flip, k0, write):
    """The ghosts of one particle: the images along x, along y, and their
    combinations (at concave corners); written from ``k0`` if ``write``;
    returns their number."""
    i, j = _node(x, y, x0, y0, dx, dy)
    if 0 <= i < kind.shape[1] and 0 <= j < kind.shape[0] and (clear[j, i] - 1) * min(dx, dy) >= radius:
        return 0  # most particles: no wall near (one look-up instead of four searches)
    # the four searches in a loop: numba compiles a callee once per constant argument, once for run-time ones
    x_lo = x_hi = y_lo = y_hi = np.nan
    for side in range(4):  # (axis, step): (0, -1), (0, 1), (1, -1), (1, 1)
        face = _wall_face(x, y, radius, kind, x0, y0, dx, dy, side // 2, 2 * (side % 2) - 1)
        if side == 0:
            x_lo = face
        elif side == 1:
            x_hi = face
        elif side == 2:
            y_lo = face
        else:
            y_hi = face
    if np.isnan(x_lo) and np.isnan(x_hi) and np.isnan(y_lo) and np.isnan(y_hi):
        return 0  # near a wall but no face along either axis in reach (and no allocation)
    xs = np.empty(2 * _MAX_IMAGES)
    ys = np.empty(2 * _MAX_IMAGES)
    fxs = np.zeros(2 * _MAX_IMAGES, dtype=np.bool_)
    fys = np.zeros(2 * _MAX_IMAGES, dtype=np.bool_)
    nx = _axis_images(x, radius, x_lo, x_hi, xs, fxs)
    ny = _axis_images(y, radius, y_lo, y_hi, ys, fys)
    k = k0
    for iy in range(ny + 1):  # the y images (iy 0: the particle's own y) ...
        for ix in range(nx + 1):  # ... alone and with each x image
            if ix == 0 and iy == 0:
                continue
            if write:
                gx[k] = x if ix == 0 else xs[ix - 1]
                gy[k] = y if iy == 0 else ys[iy - 1]
                flip[k] = (1 if ix > 0 and fxs[ix - 1] else 0) | (2 if iy > 0 and fys[iy - 1] else 0)
            k += 1
    return k - k0


def mirror_ghosts(x, y, radius, kind, x0, y0, dx, dy, clearance=None):
    """Mirror particles across the wall faces within each particle's radius.

    ``clearance`` is :func:`wall_clearance` of ``kind`` (computed here if not
    given; pass it when calling often).

    Returns ``(gx, gy, src, flip)``: ghost positions [m], the index of the
    particle each mirrors, and which velocity components it reverses
    (bit 0: x, bit 1: y).
    """
    if clearance is None:
        clearance = wall_clearance(kind)
    return _mirror_ghosts(x, y, radius, kind, clearance, x0, y0, dx, dy)


def ghost_radius(x, y, reach, extra, kind, x0, y0, dx, dy):
    r"""The radius [m] to make each particle's ghosts for (:func:`mirror_ghosts`)
    so that a ghost exists wherever a neighbour's reach covers it.

    A particle q whose reach :math:`\rho_q` (``reach``: support and
    allowance [m]) covers the image T(p) of particle p across a face has
    :math:`|x_p - x_q| \le |x_q - T x_p| < \rho_q` and p within
    :math:`\rho_q` of the face. So p's ghosts are made for the largest reach
    of the particles in the node cells within :math:`\max \rho + \max e`
    of its own (a gridded bound of those near it) plus its ``extra``
    :math:`e_p` [m] (its allowance: the motion of both until the lists are
    rebuilt), and at least its own reach. Particles off the grid take their
    own reach.
    """
    ny, nx = kind.shape
    i = np.floor((x - x0) / dx + 0.5).astype(np.int64)
    j = np.floor((y - y0) / dy + 0.5).astype(np.int64)
    on = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
    out = reach.copy()
    if not on.any():
        return out
    largest = np.zeros(kind.shape)
    np.maximum.at(largest, (j[on], i[on]), reach[on])
    cells = int(math.ceil((reach.max() + extra.max()) / min(dx, dy)))
    largest = ndimage.maximum_filter(largest, size=2 * cells + 1, mode="constant", cval=0.0)
    out[on] = np.maximum(reach[on], largest[j[on], i[on]] + extra[on])
    return out


@pjit
def ghost_transforms(x, y, gx, gy, src, flip, x0, y0, dx, dy):
    r"""The isometry that makes each ghost from its source, as integers [half cells].

    A ghost's coordinate along an axis is either its source's reflected across
    a mirror line c (the axis's bit in ``flip`` set: a wall face, or at a
    narrow channel the image of one), or its source's translated by t (0, or
    a multiple of twice the channel's width). Both c and t fall on the grid's
    half cells: the key along x is :math:`2 (c - x_0) / \Delta x` (an odd
    integer) for a reflection and :math:`2 t / \Delta x` (even) for a
    translation, and likewise along y. ``x, y`` are the sources' positions
    [m], ``gx, gy, src, flip`` those of :func:`mirror_ghosts`.

    Returns ``(kx, ky)`` (int64 per ghost). The inverse of a ghost's map has
    the same key along a reflected axis and the negated key along a
    translated one (see :func:`inverse_key`).
    """
    m = gx.shape[0]
    kx = np.empty(m, dtype=np.int64)
    ky = np.empty(m, dtype=np.int64)
    for k in prange(m):
        s = src[k]
        if flip[k] & 1:
            kx[k] = round((gx[k] + x[s] - 2.0 * x0) / dx)
        else:
            kx[k] = round(2.0 * (gx[k] - x[s]) / dx)
        if flip[k] & 2:
            ky[k] = round((gy[k] + y[s] - 2.0 * y0) / dy)
        else:
            ky[k] = round(2.0 * (gy[k] - y[s]) / dy)
    return kx, ky


@jit
def inverse_key(key, reflected):
    """The key of :func:`ghost_transforms` of the inverse map along one axis:
    a reflection is its own inverse, a translation's inverse is the opposite one."""
    return key if reflected else -key


@pjit
def _mirror_ghosts(x, y, radius, kind, clear, x0, y0, dx, dy):
    n = x.shape[0]
    count = np.zeros(n + 1, dtype=np.int64)
    dummy = np.zeros(0)
    dummy_flip = np.zeros(0, dtype=np.int8)
    write = dummy.size > 0  # False, known at run time only: one build of _ghosts_of, not one per constant
    offset0 = np.int64(0)
    for i in prange(n):
        count[i + 1] = _ghosts_of(x[i], y[i], radius[i], kind, clear, x0, y0, dx, dy, dummy, dummy, dummy_flip, offset0,
                                  write)
    offset = np.cumsum(count)
    m = offset[-1]
    gx = np.empty(m)
    gy = np.empty(m)
    flip = np.empty(m, dtype=np.int8)
    src = np.empty(m, dtype=np.int64)
    for i in prange(n):
        _ghosts_of(x[i], y[i], radius[i], kind, clear, x0, y0, dx, dy, gx, gy, flip, offset[i], not write)
        for k in range(offset[i], offset[i + 1]):
            src[k] = i
    return gx, gy, src, flip


@jit
def reflect_velocity(vx, vy, bx, by, axis):
    r"""The velocity reflected off a wall face normal to ``axis`` (0: x, 1: y)
    on a bed of gradient ``(bx, by)`` [m/s].

    The face x = const meets the bed along a curve of 3D tangent
    :math:`t = (0, 1, b_y)`; the reflection keeps the 3D velocity's component
    along t and reverses the rest within the tangent plane, so that the
    surface speed :math:`g_{kl} v^k v^l = |v|^2 + (\nabla b \cdot v)^2` is
    unchanged: :math:`v_x' = -v_x`, :math:`v_y' = v_y + 2 b_x b_y v_x / (1 + b_y^2)`
    (and the same with x and y exchanged). On a bed level along the face it
    reverses the normal component only.
    """
    if axis == 0:
        return -vx, vy + 2.0 * bx * by * vx / (1.0 + by * by)
    return vx + 2.0 * bx * by * vy / (1.0 + bx * bx), -vy


@jit
def _reflect_point(x, y, face, bx, by, axis):
    """The mirror image of (x, y) across the face at ``face`` normal to
    ``axis`` within the bed's plane of gradient ``(bx, by)``: the offset from
    the face reflected by :func:`reflect_velocity` (on a bed level along the
    face, the coordinate mirror)."""
    if axis == 0:
        rx, ry = reflect_velocity(x - face, 0.0, bx, by, axis)
        return face + rx, y + ry
    rx, ry = reflect_velocity(0.0, y - face, bx, by, axis)
    return x + rx, face + ry


@jit
def _wall_kick(ux, uy, bx, by, axis, theta, dt, g):
    r"""The velocity after a bounce off a face normal to ``axis`` at the
    fraction ``theta`` of the drift: reflected (:func:`reflect_velocity`),
    plus the normal part of the bed's pull, :math:`\Delta t (1 - 2\theta)
    (a - R a) / 2` with :math:`a = -g \nabla b / J^2` and R the reflection,
    which the half kicks on either side of the bounce miss."""
    j2 = 1.0 + bx * bx + by * by
    ax = -g * bx / j2
    ay = -g * by / j2
    rx, ry = reflect_velocity(ax, ay, bx, by, axis)
    ux, uy = reflect_velocity(ux, uy, bx, by, axis)
    c = 0.5 * dt * (1.0 - 2.0 * theta)
    return ux + c * (ax - rx), uy + c * (ay - ry)


@pjit
def keep_out_of_walls(x_old, y_old, x, y, vx, vy, kind, x0, y0, dx, dy, coef, dt, g):
    r"""Reflect particles that drifted into a wall square back out (in place).

    The position and the velocity are mirrored across the face (or faces)
    crossed within the bed's tangent plane (:func:`reflect_velocity`, with
    the bed gradient at the coordinate mirror image; ``coef``: the bicubic bed
    of :func:`landlab_sph.surface.terrain.bicubic_coefficients`), as an
    elastic bounce on the bed would. The drift
    ``dt`` [s] crossed the face at the fraction :math:`\theta` of its way;
    the bed's pull :math:`a = -g 
abla b / J^2` (``g`` [m/s^2]), reversed
    at the bounce in the particle's frame, acts :math:`\theta \Delta t` before
    it and :math:`(1 - \theta) \Delta t` after, where the leapfrog's half
    kicks give :math:`\Delta t / 2` each, so the velocity gains the normal
    part of :math:`\Delta t (1 - 2\theta) a` besides: a bounce then costs the
    integrator no order (on a bed level along the face the correction is 0).
    The wall pressure of the mirror particles needs none: it is continuous
    across the face.

    Returns, per particle, what was done (int8): 0 nothing, 1 reflected
    across an x face, 2 across a y face, 3 across both, 4 put back where it
    was with zero velocity.
    """
    n = x.shape[0]
    done = np.zeros(n, dtype=np.int8)
    x_axis, y_axis = np.int64(0), np.int64(1)  # run-time values: one build of each callee, not one per constant
    for p in prange(n):
        if node_kind_at(x[p], y[p], kind, x0, y0, dx, dy) != WALL:
            continue
        i0, j0 = _node(x_old[p], y_old[p], x0, y0, dx, dy)
        i1, j1 = _node(x[p], y[p], x0, y0, dx, dy)
        # the faces crossed, between the old square and the new one
        fx = x0 + (i0 + 0.5 * np.sign(i1 - i0)) * dx
        fy = y0 + (j0 + 0.5 * np.sign(j1 - j0)) * dy
        for mode in range(1, 4):  # 1: x only, 2: y only, 3: both
            if (mode & 1 and i1 == i0) or (mode & 2 and j1 == j0):
                continue
            # the bed's gradient at the coordinate mirror image, for the
            # reflections of the position and of the velocity
            _, bx, by, _, _, _ = bed_at(2.0 * fx - x[p] if mode & 1 else x[p], 2.0 * fy - y[p] if mode & 2 else y[p],
                                        coef, x0, y0, dx, dy)
            xr, yr = x[p], y[p]
            if mode & 1:
                xr, yr = _reflect_point(xr, yr, fx, bx, by, x_axis)
            if mode & 2:
                xr, yr = _reflect_point(xr, yr, fy, bx, by, y_axis)
            if node_kind_at(xr, yr, kind, x0, y0, dx, dy) != WALL:
                ux, uy = vx[p], vy[p]
                if mode & 1:
                    theta = (fx - x_old[p]) / (x[p] - x_old[p])
                    ux, uy = _wall_kick(ux, uy, bx, by, x_axis, theta, dt, g)
                if mode & 2:
                    theta = (fy - y_old[p]) / (y[p] - y_old[p])
                    ux, uy = _wall_kick(ux, uy, bx, by, y_axis, theta, dt, g)
                x[p] = xr
                y[p] = yr
                vx[p] = ux
                vy[p] = uy
                done[p] = mode
                break
        if done[p] == 0:
            x[p] = x_old[p]
            y[p] = y_old[p]
            vx[p] = 0.0
            vy[p] = 0.0
            done[p] = 4
    return done


@pjit
def node_kinds_at(x, y, kind, x0, y0, dx, dy):
    """:func:`node_kind_at` for arrays of points (int8 array)."""
    n = x.shape[0]
    out = np.empty(n, dtype=np.int8)
    for p in prange(n):
        out[p] = node_kind_at(x[p], y[p], kind, x0, y0, dx, dy)
    return out
