r"""Pair lists of ShallowWaterSPH's particles and their wall ghosts, kept for several steps.

A list built from the positions :math:`x_k^0` at the search radius
:math:`(1 + s) R_k`, with :math:`R_k = 2 h^{\rm cap}_k` the support of the
largest smoothing length the particle may take, holds every pair that the SPH
sums need at later positions :math:`x_k` for as long as

.. math:: |x_k - x_k^0| \le \tfrac12 s R_k \quad\text{and}\quad h_k \le h^{\rm cap}_k
          \qquad\text{for every particle } k,

because a pair within :math:`\max(2 h_i, 2 h_j) \le \max(R_i, R_j)` now was
within :math:`\max(R_i, R_j) + \tfrac12 s (R_i + R_j) \le (1 + s)\max(R_i, R_j)`
at the build, which is the lists' own (symmetric) criterion. ``s`` is the
*skin*. Wall ghosts are mirror images: a ghost moves with its source, reflected
(the set of ghosts is the one of the build, made for faces within the skinned
radius, so it covers every face a particle can come within ``R`` of). The sums
skip pairs outside both supports, so the physics does not depend on the skin
beyond round-off, except that a ghost across a face between ``R`` and
``(1 + s) R`` away may take part in the sum of a neighbour whose support reaches
it (the image the neighbour ought to see). A skin of 0 rebuilds every step.

Particles that leave at an outlet while the lists are kept lose their rows;
their entries (and their ghosts) stay in the sorted arrays with no volume, so
they add nothing to any sum and the others' lists stay valid (:meth:`remove`).

The same cell lists serve the grid-output query between builds: a particle
within ``R`` of a node now was within ``(1 + s/2) R`` of it at the build, inside
the cells of side ``(1 + s) R`` the query visits.
"""

import numpy as np

from landlab_sph._numba import jit, pjit, prange
from landlab_sph.kernels import SUPPORT
from landlab_sph.pairlist import build_search, query_pairs
from landlab_sph.walls import mirror_ghosts

__all__ = ["SurfacePairs"]


@jit
def _within(x, y, x0, y0, allowance2):
    """True if every particle is within its allowance of where it was."""
    for k in range(x.shape[0]):
        dx = x[k] - x0[k]
        dy = y[k] - y0[k]
        if dx * dx + dy * dy > allowance2[k]:
            return False
    return True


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
        Largest smoothing length each particle may take before the lists
        must be rebuilt [m].
    volume : ndarray
        Particle volumes [m^3].
    ids : ndarray
        Particle ids (the lists belong to these particles, see :meth:`valid_for`).
    skin : float
        Relative skin ``s`` >= 0 of the search radius.
    walls : tuple
        ``(kind, x0, y0, dx, dy)`` of :func:`landlab_sph.walls.mirror_ghosts`.

    After construction, :attr:`real` is the cell order: the caller reorders its
    particles by it (``store.reorder(pairs.real)``); every per-row array here
    (:attr:`h_cap`, rows of :attr:`pairs`) is in that new order.

    Attributes
    ----------
    pairs : tuple
        ``(first, count, nbr)`` of :func:`landlab_sph.pairlist.query_pairs`,
        one row per real particle.
    slots : ndarray
        Sorted index of each real particle.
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

    def __init__(self, x, y, h_cap, volume, ids, skin, walls):
        n = x.size
        r_cap = SUPPORT * h_cap
        radius = (1.0 + skin) * r_cap
        gx, gy, gsrc, gflip = mirror_ghosts(x, y, radius, *walls)
        all_xy = np.column_stack([np.concatenate([x, gx]), np.concatenate([y, gy])])
        all_radius = np.concatenate([radius, radius[gsrc]])
        order, search = build_search(all_xy, all_radius)
        slots = np.flatnonzero(order < n)
        real = order[slots]
        self.pairs = query_pairs(search, search[0][slots], all_radius[real])
        self.real = real
        self.slots = slots
        self.search = search
        self.n_sorted = order.size
        self.volume = np.concatenate([volume, volume[gsrc]])[order]
        self.h_cap = h_cap[real]
        rank = np.empty(n, dtype=np.int64)
        rank[real] = np.arange(n)
        self.gslots = np.flatnonzero(order >= n)
        ghost = order[self.gslots] - n
        self.gsrc = rank[gsrc[ghost]]
        self.gflip = gflip[ghost]
        self._g0 = search[0][self.gslots].copy()
        self._x0 = x[real].copy()
        self._y0 = y[real].copy()
        self._allowance2 = (0.5 * skin * r_cap[real]) ** 2
        self._ids = ids[real].copy()  # in the caller's new (cell) order
        self._index_slots()

    def _belong_to(self, ids):
        return ids.shape == self._ids.shape and np.array_equal(ids, self._ids)

    def valid_for(self, ids, x, y):
        """Whether the lists still hold every pair of particles ``ids`` at ``x, y``
        (the caller checks the smoothing-length caps after its solve)."""
        return self._belong_to(ids) and _within(x, y, self._x0, self._y0, self._allowance2)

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
        self.h_cap = self.h_cap[keep]
        self._x0, self._y0, self._allowance2 = self._x0[keep], self._y0[keep], self._allowance2[keep]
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
