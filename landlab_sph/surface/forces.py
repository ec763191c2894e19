r"""The force pass of the 2D shallow-water model, owning the pair lists it keeps between passes.

One pass (:meth:`SurfaceForces.compute`): the pair lists
(:class:`landlab_sph.surface.swe_pairs.SurfacePairs`, with the walls' mirror
ghosts), the smoothing lengths and SPH depths that are consistent with each
other (:func:`landlab_sph.surface.swe.solve_smoothing_length`, :math:`h = \eta
\sqrt{V/d}`), the bed under the particles
(:func:`landlab_sph.surface.terrain.sample_bed`) and the pair forces
(:func:`landlab_sph.surface.swe.pair_forces`), written to the particle store.

The lists are built for caps of h with room for its growth
(:meth:`SurfaceForces.caps`) and allowances for the particles' motion
(:meth:`SurfaceForces.allowances`), and kept while every particle stays within
its allowance; where the consistent h would pass what the lists hold they are
rebuilt with larger caps, so that h is always consistent (or at the global
maximum).
"""

import numpy as np

from landlab_sph.engine.kernels import SUPPORT
from landlab_sph.engine.pairlist import query_pairs
from landlab_sph.surface.gauge import line_flux_terms
from landlab_sph.surface.swe import cell_means_at_nodes, pair_forces, pair_table, solve_smoothing_length
from landlab_sph.surface.swe_pairs import SurfacePairs, motion_allowance
from landlab_sph.surface.terrain import sample_bed

__all__ = ["GEOMETRY", "SurfaceForces"]

GEOMETRY = ("b", "bx", "by", "bxx", "bxy", "byy")
"""The store's columns of the bed under each particle: elevation [m], gradient [-], curvature [1/m]."""

_ALLOWANCE_CEILING = 0.5
"""Largest allowance of a particle's motion between pair-list builds, in units
of its support radius (a fast particle's lists reach 1.5 times as far)."""

_CAP_ROOM = 1.05
"""Least room of a smoothing-length cap over the particle's h at the build."""

_CAPPED_ROOM = 1.5
"""Room of a new cap over the h of a particle whose h reached the old one."""

_THIN = 1.0 / 3.0
"""Particles whose h is over this fraction of the global maximum (water thinner than
(4/3)^2 of the seeding lattice's at the default maximum) have few neighbours and an h that
jumps by 10-30 % when one of them moves off: their caps get room :data:`_CAPPED_ROOM`."""

_CAP_STEPS = 8
"""Pair lists are built with room for this many force passes of each
particle's last relative change of h (at least 5 %): thin particles with few
neighbours jitter by several per cent a step."""


class SurfaceForces:
    """The force pass of ShallowWaterSPH and the pair lists it keeps.

    Parameters
    ----------
    smoothing_factor : float
        :math:`\\eta = h / \\sqrt{V/d}` [-].
    kernel : int
        Kernel code (:func:`landlab_sph.engine.kernels.kernel_code`).
    max_smoothing_length : float
        Largest smoothing length [m].
    skin : float
        Least allowance of a particle's motion, as a fraction of twice its support [-].
    steps : float
        Sub-steps of motion the allowances make room for [-] (0: only the skin).
    alpha : float
        Artificial-viscosity coefficient [-].
    g : float
        Gravitational acceleration [m/s^2].
    walls : tuple
        The walls of :class:`~landlab_sph.surface.swe_pairs.SurfacePairs` (node kinds,
        lower-left node, spacing, clearance).
    stable_step : callable
        ``stable_step(ax, ay)``: the stable sub-step [s] of the store's state with
        accelerations ``ax, ay`` [m/s^2] (for the allowances).
    accelerations : callable
        ``accelerations(vx, vy)``: the store's accelerations [m/s^2] at velocities ``vx, vy``.

    Attributes
    ----------
    valid : bool
        Whether the store holds the forces of its positions.
    lists : SurfacePairs or None
        The pair lists, kept while valid (None: rebuilt at the next pass).
    sorted : tuple or None
        ``(search, volume, h, combined)`` of the last pass: the lists' search
        points (real and ghost), their volumes and smoothing lengths, and the
        lists' function that extends a particle column to the ghosts.
    pairs : tuple or None
        ``(pairs, slots, n_sorted)`` of the last pass, for the sediment pass.
    counts : dict
        Work done so far: ``passes`` (force passes), ``particle_passes`` (their
        particles, summed), ``searches`` (pair-list builds), ``capped`` (passes
        in which some h reached its lists' limit, and so searched again) -- for
        the benchmarks and tests.
    """

    def __init__(self, *, smoothing_factor, kernel, max_smoothing_length, skin, steps, alpha, g, walls, stable_step,
                 accelerations):
        self._eta, self._kind, self._h_max = smoothing_factor, kernel, max_smoothing_length
        self._skin, self._list_steps, self._alpha, self._g = skin, steps, alpha, g
        self._walls = walls
        self._stable_step, self._accelerations = stable_step, accelerations
        self.valid = False
        self.lists = None
        self._buffer = None  # the lists' storage, reused by the next build (its contents never matter)
        self.sorted = None
        self.pairs = None
        self.counts = dict.fromkeys(("passes", "particle_passes", "searches", "capped"), 0)

    def remove(self, gone, ids):
        """Particles ``gone`` (bool, over the store of ``ids``) leave: the lists follow them or are dropped."""
        if self.lists is not None and not self.lists.remove(gone, ids):
            self.lists = None
        self.valid = False

    def caps(self, store, h):
        """Caps of h [m] for new pair lists: room for :data:`_CAP_STEPS` more
        force passes at each particle's last relative change of h, at least 5 %."""
        room = np.maximum(_CAP_ROOM, 1.0 + _CAP_STEPS * np.abs(store["h_growth"]))
        room[h >= _THIN * self._h_max] = np.maximum(room[h >= _THIN * self._h_max], _CAPPED_ROOM)
        return self._snap(room * h)

    def _snap(self, h_cap):
        """Caps within :data:`_CAPPED_ROOM` of the global maximum get the maximum: thin water
        sits there, and a pass whose h passes its cap searches again."""
        return np.where(_CAPPED_ROOM * h_cap >= self._h_max, self._h_max, h_cap)

    def allowances(self, store, h_cap):
        """How far each particle may move before new pair lists must be rebuilt [m]:
        ``skin`` / 2 of its support at least, and the distance it would go in
        ``steps`` sub-steps at its velocity and acceleration (of the last force
        pass), up to :data:`_ALLOWANCE_CEILING` of its support."""
        r_cap = SUPPORT * h_cap
        floor = 0.5 * self._skin
        if self._skin == 0.0 or self._list_steps == 0.0:
            return floor * r_cap
        st = store
        ax, ay = self._accelerations(st["vx"], st["vy"])
        dt = self._stable_step(ax, ay)  # of the last force pass (no new one: this is part of it)
        horizon = self._list_steps * dt if np.isfinite(dt) else 0.0
        return motion_allowance(r_cap, st["vx"], st["vy"], ax, ay, horizon, floor, max(floor, _ALLOWANCE_CEILING))

    def compute(self, store, bed, sample=True):
        """Pair lists, smoothing lengths and depth, the bed under the particles
        (from the bed's bicubic patches ``bed = (coef, x0, y0, dx, dy)``, unless
        ``sample`` is False: the drift onto the bed left it in the store), pair
        forces, written to ``store`` (which the lists re-sort when rebuilt)."""
        st = store
        lists = self.lists
        buffer = self._buffer  # overwritten by a rebuild: the old lists are then of no use
        limit = None if lists is None else lists.limits(st.ids, st["x"], st["y"])
        if limit is not None:
            lists.move(st["x"], st["y"])
        else:
            lists = None
        h_cap = None
        # Newton's first guess: h carried on by its last relative change (at most 10 %)
        guess = st["h"] * (1.0 + np.clip(st["h_growth"], -0.1, 0.1))
        while True:
            if lists is None:
                if h_cap is None:
                    h_cap = self.caps(st, st["h"])
                lists = SurfacePairs(st["x"], st["y"], h_cap, self.allowances(st, h_cap), st["volume"], st.ids,
                                     self._walls, buffer)
                buffer = self._buffer = lists.buffer
                self.counts["searches"] += 1
                st.reorder(lists.real)  # real particles in cell order (locality); ghosts follow
                guess = guess[lists.real]
                limit = lists.limits(st.ids, st["x"], st["y"])
            limit = np.minimum(limit, self._h_max)
            spos = lists.search[0]
            h, d, om, _ = solve_smoothing_length(
                *lists.pairs, lists.slots, spos[:, 0], spos[:, 1], lists.volume, guess, limit,
                self._eta, self._kind, 1e-10,
            )
            capped = (h >= limit) & (limit < self._h_max)
            if not capped.any():
                break
            self.counts["capped"] += h_cap is None  # once per pass
            # rebuild: the capped get 1.5 times their h now, the others room from their h now
            h_cap = self.caps(st, h)
            h_cap[capped] = self._snap(_CAPPED_ROOM * h[capped])
            lists = None
        self.lists = lists
        self.counts["passes"] += 1
        self.counts["particle_passes"] += len(st)
        st["h_growth"] = h / st["h"] - 1.0
        st["h"], st["depth"], st["omega"] = h, d, om
        if sample:
            geom = sample_bed(st["x"], st["y"], *bed)
            for name, a in zip(GEOMETRY, geom):
                st[name] = a

        data = pair_table(lists.row_of_slot, lists.flip_of_slot, spos, lists.volume, h, st["vx"], st["vy"], om, d,
                          st["bx"], st["by"], self._g)
        fx, fy, approach = pair_forces(*lists.pairs, lists.slots, data, self._alpha, self._kind)
        st["fx"], st["fy"], st["approach"] = fx, fy, approach
        self.sorted = (lists.search, lists.volume, data[:, 5].copy(), lists.combined)
        self.pairs = (lists.pairs, lists.slots, lists.n_sorted)  # for the sediment pass
        self.valid = True

    # ------------------------------------------------ the field of the last pass
    def line_flux_terms(self, store, segments, dh):
        """Flux [m^3/s] through each of ``segments`` (m, 4) [m] of the particles of the last pass, and the
        shift [m^3] of their smoothing lengths' change ``dh`` [m] (store order)
        (:func:`landlab_sph.surface.gauge.line_flux_terms`, wall ghosts included); (m, 2)."""
        search, volume, h, combined = self.sorted
        return line_flux_terms(segments, search[0][:, 0], search[0][:, 1], volume, h, combined(store["vx"], 1),
                               combined(store["vy"], 2), combined(dh, 0), self._kind)

    def cell_means(self, store, xy, dx, dy):
        """Depth [m] and velocity [m/s] averaged over the cells (dx x dy [m]) of the nodes at ``xy`` (k, 2) [m]
        (:func:`landlab_sph.surface.swe.cell_means_at_nodes`, wall ghosts included)."""
        search, volume, h, combined = self.sorted
        half_diagonal = 0.5 * np.hypot(dx, dy)  # the lists hold what reaches the cell
        pairs = query_pairs(search, xy, np.zeros(xy.shape[0]), np.full(xy.shape[0], half_diagonal))
        return cell_means_at_nodes(*pairs, xy[:, 0], xy[:, 1], dx, dy, search[0][:, 0], search[0][:, 1], volume, h,
                                   combined(store["vx"], 1), combined(store["vy"], 2), self._kind)
