r"""Pair lists of ShallowWaterSPH's particles and their wall ghosts, kept for several steps.

Each particle k has a cap :math:`R_k = 2 h^{\rm cap}_k` of its support and an
*allowance* :math:`a_k \ge 0` [m]. A list built from the positions
:math:`x_k^0` with the criterion :math:`|x_i^0 - x_j^0| < \max(R_i, R_j) + a_i
+ a_j` (:mod:`landlab_sph.engine.pairlist`) holds every pair that the SPH sums need at
later positions :math:`x_k` (displacements :math:`\delta_k = |x_k - x_k^0|`)
and smoothing lengths :math:`h_k` for as long as

.. math:: (2 h_k - R_k)^+ + \delta_k \le a_k \qquad\text{for every particle } k,

that is, the allowance pays for the particle's motion and for any growth of
its support beyond the cap. A pair within :math:`\max(2 h_i, 2 h_j)` now,
say :math:`2 h_i \ge 2 h_j`, was within :math:`2 h_i + \delta_i + \delta_j \le
R_i + (2 h_i - R_i)^+ + \delta_i + \delta_j \le R_i + a_i + a_j` at the build.
The same bound covers a row's own gather (pairs within :math:`2 h_k`) and a
grid node's (:math:`|x_q - x_j^0| < R_j + a_j`). So between builds each
particle's smoothing length is bounded by :meth:`SurfacePairs.limits`,
:math:`(R_k + a_k - \delta_k) / 2`, and the lists are rebuilt when a particle
has moved past its allowance or its consistent h would pass that bound.

The allowances are the caller's choice: a uniform relative *skin* s
(:math:`a_k = \tfrac12 s R_k`) works, but allowances that follow each
particle's expected motion (:func:`motion_allowance`) let water at rest keep
tight lists while a fast front gets the room it needs. Wall ghosts are mirror
images: a ghost moves with its source, reflected, and has its source's cap and
allowance (the set of ghosts is the one of the build, made for faces within
:math:`R_k + a_k` and within the reach of every neighbour's support,
:func:`landlab_sph.surface.walls.ghost_radius`, so it covers every face a
support can reach before a rebuild). A ghost T(q) of particle q (T the
reflection, or at a narrow channel the translation, that makes it) is paired
with a real particle p only if p has the ghost :math:`T^{-1}(p)`: the pairs
p-T(q) and q-:math:`T^{-1}`(p) are then one interaction, at the same distance,
and the force that the sum of p gets from it is the reaction of the one q
gets, so that the wall forces are the gradient of the energy built from the
depths (with the same neighbours). Beside the end of a wall (a convex corner)
a particle has no image across the face its neighbours are mirrored across,
and does not see their images. The sums skip pairs outside both supports, so the physics
does not depend on the allowances beyond round-off. Allowances of
0 rebuild the lists at every move.

Particles that leave at an outlet while the lists are kept lose their rows;
their entries (and their ghosts) stay in the sorted arrays with no volume, so
they add nothing to any sum and the others' lists stay valid (:meth:`remove`).
"""

import math

import numpy as np

from landlab_sph.engine._numba import jit, pjit, prange
from landlab_sph.engine.kernels import SUPPORT
from landlab_sph.engine.pairlist import build_search, query_pairs
from landlab_sph.surface.walls import ghost_radius, ghost_transforms, inverse_key, mirror_ghosts

__all__ = ["SurfacePairs", "motion_allowance"]


@pjit
def motion_allowance(r_cap, vx, vy, ax, ay, horizon, floor, ceiling):
    r"""Allowances [m] for lists meant to last ``horizon`` [s]: the distance
    :math:`|v| \tau + \tfrac12 |a| \tau^2` each particle would go at its
    velocity [m/s] and acceleration [m/s^2], kept within ``floor`` and
    ``ceiling`` times its support ``r_cap`` [m]. A non-finite velocity or
    acceleration gets the floor (the step that made it fails on its own)."""
    n = r_cap.shape[0]
    out = np.empty(n)
    for k in prange(n):
        go = (math.sqrt(vx[k] * vx[k] + vy[k] * vy[k])
              + 0.5 * math.sqrt(ax[k] * ax[k] + ay[k] * ay[k]) * horizon) * horizon
        if not go >= 0.0:  # NaN
            go = 0.0
        out[k] = min(max(go, floor * r_cap[k]), ceiling * r_cap[k])
    return out


@jit
def _limits(x, y, x0, y0, allowance, reach, out):
    """Largest smoothing length of each particle the lists hold, (reach -
    displacement) / SUPPORT, into ``out``; False (and ``out`` unfinished) as
    soon as one particle has moved past its allowance."""
    for k in range(x.shape[0]):
        dx = x[k] - x0[k]
        dy = y[k] - y0[k]
        d2 = dx * dx + dy * dy
        if d2 > allowance[k] * allowance[k]:
            return False
        out[k] = (reach[k] - math.sqrt(d2)) / SUPPORT
    return True


@pjit
def _keep_mutual_ghost_pairs(first, count, nbr, ghost_of_slot, kx, ky, flip, own_first, own):
    """Drop from each row's list (in place: ``nbr`` compacted, ``count``
    shortened) the ghosts T(q) whose inverse map the row's particle has no
    ghost of (see the module's docstring). ``ghost_of_slot``: the ghost index of
    each sorted slot (-1: a real particle); ``kx, ky, flip``: each ghost's map
    (:func:`landlab_sph.surface.walls.ghost_transforms`); ``own[own_first[k]:
    own_first[k + 1]]``: the ghosts of row k."""
    for k in prange(first.shape[0]):
        w = first[k]
        for p in range(first[k], first[k] + count[k]):
            j = nbr[p]
            g = ghost_of_slot[j]
            keep = g < 0
            if not keep:
                f = flip[g]
                ikx = inverse_key(kx[g], f & 1)
                iky = inverse_key(ky[g], f & 2)
                for q in range(own_first[k], own_first[k + 1]):
                    o = own[q]
                    if flip[o] == f and kx[o] == ikx and ky[o] == iky:
                        keep = True
                        break
            if keep:
                nbr[w] = j
                w += 1
        count[k] = w - first[k]


@pjit
def _move(spos, slots, x, y, x0, y0, gslots, gsrc, gflip, g0):
    """Sorted positions of the real particles and their ghosts at ``x, y``."""
    for k in prange(slots.shape[0]):
        spos[slots[k], 0] = x[k]
        spos[slots[k], 1] = y[k]
    for m in prange(gslots.shape[0]):
        s = gsrc[m]
        if s < 0:  # the source has left: the ghost stays, with no volume
            continue
        sx = -1.0 if gflip[m] & 1 else 1.0
        sy = -1.0 if gflip[m] & 2 else 1.0
        spos[gslots[m], 0] = g0[m, 0] + sx * (x[s] - x0[s])
        spos[gslots[m], 1] = g0[m, 1] + sy * (y[s] - y0[s])


class SurfacePairs:
    """Pair lists of real particles and mirror ghosts, built once and moved.

    Parameters
    ----------
    x, y : ndarray
        Particle positions [m] (store order).
    h_cap : ndarray
        Cap of each particle's smoothing length [m]: the lists hold its
        neighbours up to its support there, ``SUPPORT * h_cap``, plus its
        allowance.
    allowance : ndarray
        Each particle's allowance [m], >= 0: how far it may move, or its support
        grow beyond the cap's, before the lists must be rebuilt.
    volume : ndarray
        Particle volumes [m^3].
    ids : ndarray
        Particle ids (the lists belong to these particles, see :meth:`limits`).
    walls : tuple
        ``(kind, x0, y0, dx, dy[, clearance])`` of :func:`landlab_sph.surface.walls.mirror_ghosts`.
    buffer : ndarray of int32, optional
        Storage for the lists (:attr:`buffer` of lists no longer in use).

    After construction, :attr:`real` is the cell order: the caller reorders its
    particles by it (``store.reorder(pairs.real)``); every per-row array here
    (rows of :attr:`pairs`, :meth:`limits`) is in that new order.

    Between builds call :meth:`limits` for the current positions, then
    :meth:`move`.

    Attributes
    ----------
    pairs : tuple
        ``(first, count, nbr)`` of :func:`landlab_sph.engine.pairlist.query_pairs`,
        one row per real particle.
    slots : ndarray
        Sorted index of each real particle.
    buffer : ndarray
        The storage the lists are written in, for the next build.
    search : tuple
        The sorted search structure; ``search[0]`` holds the current sorted
        positions (see :meth:`move`).
    volume : ndarray
        Volumes of the sorted particles [m^3].
    n_sorted : int
        Real particles plus ghosts.
    row_of_slot, flip_of_slot : ndarray
        For each sorted slot, the row (store index) whose values it takes and
        which velocity components it reverses (a ghost's mirror axes; bit 0: x,
        bit 1: y). Slots of particles that left take row 0 (they have no volume).
    """

    def __init__(self, x, y, h_cap, allowance, volume, ids, walls, buffer=None):
        n = x.size
        r_cap = SUPPORT * h_cap
        radius = ghost_radius(x, y, r_cap + allowance, allowance, *walls[:5])
        gx, gy, gsrc, gflip = mirror_ghosts(x, y, radius, *walls)
        all_xy = np.column_stack([np.concatenate([x, gx]), np.concatenate([y, gy])])
        all_radius = np.concatenate([r_cap, r_cap[gsrc]])
        all_allowance = np.concatenate([allowance, allowance[gsrc]])
        order, search = build_search(all_xy, all_radius, allowance=all_allowance)
        slots = np.flatnonzero(order < n)
        real = order[slots]
        first, count, nbr, self.buffer = query_pairs(search, search[0][slots], all_radius[real],
                                                     all_allowance[real], buffer, storage=True)
        self.real = real
        self.slots = slots
        self.search = search
        self.n_sorted = order.size
        self.volume = np.concatenate([volume, volume[gsrc]])[order]
        rank = np.empty(n, dtype=np.int64)
        rank[real] = np.arange(n)
        self.gslots = np.flatnonzero(order >= n)
        ghost = order[self.gslots] - n
        self.gsrc = rank[gsrc[ghost]]
        self.gflip = gflip[ghost]
        if ghost.size:  # only mutual ghost pairs (see the class's docstring)
            kx, ky = ghost_transforms(x, y, gx, gy, gsrc, gflip, *walls[1:5])
            ghost_of_slot = np.full(order.size, -1, dtype=np.int64)
            ghost_of_slot[self.gslots] = np.arange(ghost.size)
            own = np.argsort(self.gsrc, kind="stable")
            own_first = np.searchsorted(self.gsrc[own], np.arange(n + 1))
            _keep_mutual_ghost_pairs(first, count, nbr, ghost_of_slot, kx[ghost], ky[ghost], self.gflip, own_first,
                                     own)
        self.pairs = (first, count, nbr)
        self._g0 = search[0][self.gslots].copy()
        self._x0 = x[real].copy()
        self._y0 = y[real].copy()
        self._allowance = allowance[real].copy()
        self._reach = r_cap[real] + self._allowance
        self._ids = ids[real].copy()  # in the caller's new (cell) order
        self._index_slots()

    def _belong_to(self, ids):
        return ids.shape == self._ids.shape and np.array_equal(ids, self._ids)

    def limits(self, ids, x, y):
        """The largest smoothing length [m] of each of the particles ``ids``
        (store order) at ``x, y`` that the lists hold, or None if they do not
        belong to these particles or one has moved past its allowance."""
        out = np.empty(x.shape[0])
        if self._belong_to(ids) and _limits(x, y, self._x0, self._y0, self._allowance, self._reach, out):
            return out
        return None

    def remove(self, gone, ids):
        """Drop the rows of the particles ``gone`` (bool over the rows) that
        left the model; their sorted entries and ghosts stay, with no volume,
        so that the lists stay valid for the others. ``ids`` are the particles'
        ids before the removal. Returns False (the lists are then of no further
        use) if the lists did not belong to those particles or none is left."""
        keep = ~gone
        if not (self._belong_to(ids) and keep.any()):
            return False
        self.volume = self.volume.copy()
        self.volume[self.slots[gone]] = 0.0
        dead = gone[self.gsrc]
        self.volume[self.gslots[dead]] = 0.0
        new_row = np.cumsum(keep) - 1
        self.gsrc = np.where(dead, -1, new_row[self.gsrc])
        first, count, nbr = self.pairs
        self.pairs = (first[keep], count[keep], nbr)
        self.slots = self.slots[keep]
        self._x0, self._y0 = self._x0[keep], self._y0[keep]
        self._allowance, self._reach = self._allowance[keep], self._reach[keep]
        self._ids = self._ids[keep]
        self._index_slots()
        return True

    def move(self, x, y):
        """Put the real particles (store order) at ``x, y`` and their ghosts at their images."""
        _move(self.search[0], self.slots, x, y, self._x0, self._y0, self.gslots, self.gsrc, self.gflip, self._g0)

    def combined(self, a, flip_bit=0):
        """Per-particle values ``a`` (store order) on the sorted real + ghost particles;
        ``flip_bit`` (1: x, 2: y) negates the ghosts' values mirrored in that axis.
        Slots of particles that left (and their ghosts) take the first particle's
        values: they have no volume, so their values only need to be harmless."""
        out = a[self.row_of_slot]
        if flip_bit:
            out = np.where(self.flip_of_slot & flip_bit, -out, out)
        return out

    def _index_slots(self):
        self.row_of_slot = np.zeros(self.n_sorted, dtype=np.int64)
        self.row_of_slot[self.slots] = np.arange(self.slots.size)
        self.row_of_slot[self.gslots] = np.maximum(self.gsrc, 0)
        self.flip_of_slot = np.zeros(self.n_sorted, dtype=np.int8)
        self.flip_of_slot[self.gslots] = self.gflip
