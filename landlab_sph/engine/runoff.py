r"""Particles born from raster runoff: node stores that release particles.

Engine layer (numpy only, no Landlab). A :class:`RunoffSource` holds one water
store per grid node [m^3]. Each step the runoff rate at the nodes
(``water__unit_flux_in`` [m/s]) adds

.. math:: \Delta V_i = r_i \, A_i \, \Delta t

to the stores, and every store that holds at least one particle volume
:math:`V_p` gives birth to :math:`\lfloor S_i / V_p \rfloor` particles of volume
:math:`V_p` at its node, which leave the store. Water waiting in a store is
water on the ground: :meth:`RunoffSource.lose` takes infiltration and
evaporation from it at a rate of water depth over its cell,
:math:`\min(S_i, r_i A_i \Delta t)`. Water that another component puts on the
ground (:meth:`RunoffSource.give`) joins the stores like runoff. The budget
closes exactly (to round-off): ``added + given == stored + born + passed + lost``.

Two modes:

* **local** (no routing): water is stored, and particles are born, where it falls;
* **channel** (``receiver`` and ``is_channel`` given): water falling on a
  hillslope node (``is_channel`` False) moves down the ``receiver`` graph to the
  first channel node on its path and is stored there, so particles are born only
  in channels. The hillslope routing is *instantaneous*: water reaches the
  channel within the step in which it falls (zero travel time on hillslopes; the
  travel time that matters, in the channels, is the particles'). A path that
  reaches no channel node ends at its last node (a pit, where ``receiver[i] ==
  i``) and the water is born there.

Nodes of kind ``WALL`` (see :mod:`landlab_sph.surface.walls`) are outside the domain:
runoff on them is ignored (not added), and no node may drain into one. Water
that falls on, or is routed to, an ``OUTLET`` node leaves the domain at once,
counted in :attr:`RunoffSource.passed`.
"""

import math

import numpy as np

from landlab_sph.engine.nodes import OPEN, OUTLET, WALL

__all__ = ["RunoffSource", "terminal_nodes"]

# a store this close below one particle volume (relative) already gives birth,
# so that round-off in the accumulation never delays a birth by a step
_BIRTH_TOLERANCE = 1e-10

_SUMS = ("added", "born", "passed", "lost", "given")
"""The running sums of a :class:`RunoffSource` [m^3], in its state."""


def terminal_nodes(receiver, is_channel, stop=None):
    """Where the water of each node ends up: the first channel node downstream.

    Parameters
    ----------
    receiver : (n,) int array
        Flow receiver of each node (``receiver[i] == i`` at pits and boundaries).
    is_channel : (n,) bool array
        True at channel nodes; water stops at the first one on its path.
    stop : (n,) bool array, optional
        More nodes where water stops (e.g. outlets and walls).

    Returns
    -------
    (n,) int64 array
        The node at which the water of each node stops (itself for channel
        nodes, stop nodes and pits).

    Raises
    ------
    ValueError
        If ``receiver`` has out-of-range entries or a cycle.

    Examples
    --------
    A line of four nodes draining to node 0; node 1 is a channel node:

    >>> import numpy as np
    >>> terminal_nodes(np.array([0, 0, 1, 2]), np.array([False, True, False, False])).tolist()
    [0, 1, 1, 1]
    """
    receiver = np.asarray(receiver)
    n = receiver.size
    if receiver.ndim != 1 or not np.issubdtype(receiver.dtype, np.integer):
        raise ValueError("receiver: expected a 1-D integer array of node ids")
    if n and (receiver.min() < 0 or receiver.max() >= n):
        raise ValueError(f"receiver: node ids must be in [0, {n})")
    halt = np.asarray(is_channel, dtype=bool).copy()
    if stop is not None:
        halt |= np.asarray(stop, dtype=bool)
    target = np.where(halt, np.arange(n), receiver).astype(np.int64)
    # pointer doubling: after k passes every path of length < 2**k has reached its end
    for _ in range(max(1, math.ceil(math.log2(max(n, 2)))) + 1):
        nxt = target[target]
        if np.array_equal(nxt, target):
            return target
        target = nxt
    raise ValueError("receiver: the receiver graph has a cycle (water never stops)")


class _Sum:
    """A running sum with Neumaier compensation (round-off free to ~1 ulp)."""

    __slots__ = ("total", "carry")

    def __init__(self):
        self.total = 0.0
        self.carry = 0.0

    def add(self, value):
        t = self.total + value
        if abs(self.total) >= abs(value):
            self.carry += (self.total - t) + value
        else:
            self.carry += (value - t) + self.total
        self.total = t

    @property
    def value(self):
        return self.total + self.carry


class RunoffSource:
    r"""Node stores of runoff water that give birth to particles.

    Parameters
    ----------
    n_nodes : int
        Number of grid nodes.
    cell_area : float or (n_nodes,) array
        Area that drains into each node's store [m^2] (``dx * dy`` on a raster).
    particle_volume : float
        Volume of each new particle [m^3], > 0.
    receiver : (n_nodes,) int array, optional
        Flow receiver of each node; with ``is_channel`` it selects channel mode.
    is_channel : (n_nodes,) bool array, optional
        True at channel nodes (drainage area above a threshold); hillslope water
        is routed, instantaneously, to the first channel node down ``receiver``.
    node_kind : (n_nodes,) int array, optional
        :data:`~landlab_sph.surface.walls.OPEN`, ``WALL`` or ``OUTLET`` per node (as from
        :func:`landlab_sph.surface.walls.classify_nodes`); default all open. Runoff on
        walls is ignored; water reaching an outlet leaves at once (``passed``).
    seed : int or None, optional
        Seed of the random generator used by :meth:`jitter`.

    Examples
    --------
    Rain of 36 mm/h (1e-5 m/s) for 1000 s on one 10 m x 10 m cell fills 1 m^3:
    with particles of 0.3 m^3 three are born and 0.1 m^3 stays in the store.

    >>> import numpy as np
    >>> src = RunoffSource(n_nodes=3, cell_area=100.0, particle_volume=0.3)
    >>> rate = np.array([0.0, 1e-5, 0.0])
    >>> births = [src.step(rate, 10.0) for _ in range(100)]
    >>> nodes = np.concatenate([b[0] for b in births])
    >>> nodes.tolist(), round(src.stored, 12), round(src.born, 12)
    ([1, 1, 1], 0.1, 0.9)
    >>> abs(src.added - src.stored - src.born - src.passed) < 1e-15
    True
    """

    def __init__(
        self,
        n_nodes,
        cell_area,
        particle_volume,
        *,
        receiver=None,
        is_channel=None,
        node_kind=None,
        seed=None,
    ):
        n = int(n_nodes)
        if n < 1 or n != n_nodes:
            raise ValueError(f"n_nodes: expected an integer >= 1, got {n_nodes!r}")
        self._n = n
        area = np.broadcast_to(np.asarray(cell_area, dtype=float), (n,)).copy()
        if not (np.all(np.isfinite(area)) and np.all(area > 0.0)):
            raise ValueError("cell_area: expected finite values > 0 [m^2]")
        pv = float(particle_volume)
        if not (np.isfinite(pv) and pv > 0.0):
            raise ValueError(f"particle_volume: expected a finite number > 0 [m^3], got {particle_volume!r}")
        self._volume = pv
        kind = np.full(n, OPEN, dtype=np.int8) if node_kind is None else np.asarray(node_kind).ravel()
        if kind.shape != (n,) or not np.all(np.isin(kind, (OPEN, WALL, OUTLET))):
            raise ValueError(f"node_kind: expected {n} values among OPEN, WALL, OUTLET")
        # walls take no runoff: their area is zeroed once, here
        self._area = np.where(kind == WALL, 0.0, area)
        self._outlet = kind == OUTLET
        if (receiver is None) != (is_channel is None):
            raise ValueError("receiver, is_channel: give both (channel mode) or neither (local mode)")
        self._channel_mode = receiver is not None
        self._stop = kind != OPEN
        self._wall = kind == WALL
        self._target = np.arange(n, dtype=np.int64)
        if self._channel_mode:
            self._target = self._targets(receiver, is_channel)
        self._store = np.zeros(n)
        self._added = _Sum()
        self._born = _Sum()
        self._passed = _Sum()
        self._lost = _Sum()
        self._given = _Sum()
        self._rng = np.random.default_rng(seed)

    # ------------------------------------------------------------ properties
    @property
    def particle_volume(self):
        """Volume of each new particle [m^3]."""
        return self._volume

    @property
    def least_store(self):
        """The lowest water a store can hold [m^3]: a store within the birth
        tolerance (1e-10 relative) below one particle volume gives birth, so
        it can hold down to -1e-10 V_p (owed water, counted in the budget)."""
        return -_BIRTH_TOLERANCE * self._volume

    @property
    def channel_mode(self):
        """True when hillslope water is routed to channel nodes."""
        return self._channel_mode

    @property
    def target(self):
        """The node where each node's runoff is stored and born (a copy)."""
        return self._target.copy()

    @property
    def store_at_node(self):
        """Water waiting in each node's store [m^3] (a read-only view)."""
        view = self._store.view()
        view.flags.writeable = False
        return view

    @property
    def stored(self):
        """Water in the node stores [m^3]."""
        return math.fsum(self._store)

    @property
    def added(self):
        """Runoff added since construction [m^3] (walls excluded)."""
        return self._added.value

    @property
    def born(self):
        """Water that left the stores as new particles [m^3]."""
        return self._born.value

    @property
    def passed(self):
        """Water that reached an outlet node on the raster and left at once [m^3]."""
        return self._passed.value

    @property
    def lost(self):
        """Water that infiltrated, evaporated or was taken from the stores [m^3] (:meth:`lose`)."""
        return self._lost.value

    @property
    def given(self):
        """Water put into the stores by :meth:`give` [m^3]."""
        return self._given.value

    @property
    def budget(self):
        """``added``, ``given``, ``stored``, ``born``, ``passed``, ``lost`` and ``residual`` [m^3]."""
        added, given, stored, born, passed, lost = (self.added, self.given, self.stored, self.born, self.passed,
                                                    self.lost)
        return {
            "added": added,
            "given": given,
            "stored": stored,
            "born": born,
            "passed": passed,
            "lost": lost,
            "residual": added + given - stored - born - passed - lost,
        }

    # ------------------------------------------------------------------ step
    def step(self, rate_at_node, dt):
        """Add ``rate * area * dt`` to the stores and release the births.

        Parameters
        ----------
        rate_at_node : (n_nodes,) array_like
            Runoff rate ``water__unit_flux_in`` [m/s], finite and >= 0.
        dt : float
            Duration [s], finite and >= 0.

        Returns
        -------
        nodes : (n_births,) int64 array
            Node of each new particle (a node repeats when it gives several).
        volumes : (n_births,) float array
            Volume of each new particle [m^3] (all ``particle_volume``).

        Raises
        ------
        ValueError
            If the rate is negative, non-finite or of the wrong size, or ``dt`` is
            not finite and >= 0.
        """
        dt = float(dt)
        if not (np.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"dt: expected a finite number >= 0 [s], got {dt!r}")
        rate = np.asarray(rate_at_node, dtype=float)
        if rate.shape != (self._n,):
            raise ValueError(f"water__unit_flux_in: expected {self._n} values at nodes, got shape {rate.shape}")
        if not np.all(np.isfinite(rate)):
            bad = int(np.flatnonzero(~np.isfinite(rate))[0])
            raise ValueError(f"water__unit_flux_in: non-finite value {rate[bad]!r} at node {bad}")
        if np.any(rate < 0.0):
            bad = int(np.flatnonzero(rate < 0.0)[0])
            raise ValueError(f"water__unit_flux_in: negative runoff rate {rate[bad]!r} m/s at node {bad}")
        if dt > 0.0 and rate.any():
            self._accumulate(rate * self._area * dt)
        return self._release()

    def give(self, volume_at_node):
        """Put water [m^3 per node] into the stores, routed and born like runoff.

        For water that another component put on the ground (an increase of
        ``surface_water__depth`` times the cell area); none goes on walls, and
        what reaches an outlet leaves at once (``passed``). The next
        :meth:`step` releases the stores that hold a particle volume.

        Parameters
        ----------
        volume_at_node : (n_nodes,) array_like
            Volumes [m^3], finite and >= 0.

        Returns
        -------
        float
            The volume given [m^3] (walls excluded), counted in :attr:`given`.

        Raises
        ------
        ValueError
            If the volumes are negative, non-finite or of the wrong size.
        """
        volume = np.asarray(volume_at_node, dtype=float)
        if volume.shape != (self._n,) or not np.all(np.isfinite(volume)) or np.any(volume < 0.0):
            raise ValueError(f"volume_at_node: expected {self._n} finite volumes >= 0 [m^3] at nodes")
        volume = np.where(self._wall, 0.0, volume)
        total = float(np.sum(volume))
        self._given.add(total)
        self._deliver(volume)
        return total

    def lose(self, infiltration_at_node, evaporation_at_node, dt):
        r"""Take infiltration and evaporation from the stores over ``dt``.

        Each store loses :math:`\min(S_i, (f_i + e_i) A_i \Delta t)`, shared
        between the two in proportion to the rates (as the particles do,
        :func:`landlab_sph.surface.losses.column_losses`).

        Parameters
        ----------
        infiltration_at_node, evaporation_at_node : float or (n_nodes,) array_like
            Loss rates of water depth at the store's node [m/s], >= 0.
        dt : float
            Duration [s], >= 0.

        Returns
        -------
        infiltrated, evaporated : float
            The volumes lost [m^3].
        """
        wet = np.flatnonzero(self._store)
        if wet.size == 0 or dt == 0.0:
            return 0.0, 0.0
        f = np.broadcast_to(np.asarray(infiltration_at_node, dtype=float), (self._n,))[wet]
        e = np.broadcast_to(np.asarray(evaporation_at_node, dtype=float), (self._n,))[wet]
        held = self._store[wet]
        demand = (f + e) * self._area[wet] * dt
        lost = np.where(demand >= held, held, demand)
        share = np.divide(f, f + e, out=np.zeros_like(held), where=f + e > 0.0)
        self._store[wet] = np.where(demand >= held, 0.0, held - lost)
        infiltrated = float(np.sum(lost * share))
        total = float(np.sum(lost))
        self._lost.add(total)
        return infiltrated, total - infiltrated

    def _targets(self, receiver, is_channel):
        n = self._n
        is_channel = np.asarray(is_channel, dtype=bool).ravel()
        if is_channel.shape != (n,) or np.asarray(receiver).shape != (n,):
            raise ValueError(f"receiver, is_channel: expected arrays of {n} values")
        target = terminal_nodes(receiver, is_channel, stop=self._stop)
        walls = np.flatnonzero(self._wall[target] & ~self._wall)
        if walls.size:
            i = int(walls[0])
            raise ValueError(f"receiver: node {i} drains into wall node {int(target[i])}")
        return target

    def reroute(self, receiver, is_channel):
        """New routing (after the bed changed); the stored water follows it.

        Each store's water moves to the new target of its node, so the budget
        is unchanged (water whose new target is an outlet leaves: ``passed``).

        Parameters
        ----------
        receiver : (n_nodes,) int array
            New flow receiver of each node.
        is_channel : (n_nodes,) bool array
            New channel mask.
        """
        self._target = self._targets(receiver, is_channel)
        self._channel_mode = True
        held = self._store.copy()
        self._store[:] = 0.0
        self._deliver(held)

    def _accumulate(self, volume):
        self._added.add(float(np.sum(volume)))
        self._deliver(volume)

    def _deliver(self, volume):
        """Put ``volume`` [m^3 per node] into the stores of the nodes' targets."""
        wet = np.flatnonzero(volume)
        target = self._target[wet]
        np.add.at(self._store, target, volume[wet])
        out = np.flatnonzero(self._outlet[target])
        if out.size:
            gone = np.unique(target[out])
            self._passed.add(float(np.sum(self._store[gone])))
            self._store[gone] = 0.0

    def _release(self):
        pv = self._volume
        full = np.flatnonzero(self._store >= pv * (1.0 - _BIRTH_TOLERANCE))
        if full.size == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        count = np.maximum(1, np.floor(self._store[full] / pv + _BIRTH_TOLERANCE)).astype(np.int64)
        self._store[full] -= count * pv
        nodes = np.repeat(full, count)
        self._born.add(nodes.size * pv)
        return nodes, np.full(nodes.size, pv)

    def get_state(self):
        """Everything that evolves (stores, routing, sums, random state), as
        a dict of arrays and plain numbers (for checkpoints; see :meth:`set_state`)."""
        state = {"store": self._store.copy(), "target": self._target.copy(), "channel_mode": self._channel_mode}
        for name in _SUMS:
            total = getattr(self, "_" + name)
            state[name] = np.array([total.total, total.carry])
        state["rng"] = self._rng.bit_generator.state
        return state

    def set_state(self, state):
        """Restore a :meth:`get_state` (of a source of as many nodes).

        Raises
        ------
        ValueError
            If the node arrays do not have ``n_nodes`` values.
        """
        store, target = np.asarray(state["store"], dtype=float), np.asarray(state["target"], dtype=np.int64)
        if store.shape != (self._n,) or target.shape != (self._n,):
            raise ValueError(f"state: expected node stores and targets of {self._n} values")
        self._store = store.copy()
        self._target = target.copy()
        self._channel_mode = bool(state["channel_mode"])
        for name in _SUMS:
            total = getattr(self, "_" + name)
            total.total, total.carry = (float(v) for v in state[name])
        self._rng.bit_generator.state = state["rng"]

    def jitter(self, nodes, dx, dy, spread=0.98):
        """Random offsets of new particles from a point, inside a box [m].

        Uniform in ``(-spread / 2, spread / 2) * dx`` and ``* dy``; with the
        default spread and the cell size, a particle is strictly inside its
        node's cell. Deterministic given ``seed``.

        Parameters
        ----------
        nodes : (k,) array
            Nodes of the births (only the count is used).
        dx, dy : float
            Size of the box [m] (the cell size for offsets from the node).
        spread : float, optional
            Fraction of the box the offsets cover, in (0, 1) [-].

        Returns
        -------
        ox, oy : (k,) float arrays
            Offsets to add to the node's x and y [m].
        """
        k = np.asarray(nodes).size
        u = self._rng.random((2, k)) - 0.5
        return spread * dx * u[0], spread * dy * u[1]
