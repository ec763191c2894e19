"""Runoff births on a Landlab raster, shared by both components.

:class:`GridRunoff` holds the :class:`landlab_sph.engine.runoff.RunoffSource` of a
component (its node stores, routing and random generator) and reads what it
needs from the grid: the runoff rate ``water__unit_flux_in`` [m/s] and, in
channel mode, the flow routing (``flow__receiver_node`` and ``drainage_area``
of a FlowAccumulator, see :func:`landlab_sph.job.dem.channel_routing`). Each
step adds ``rate * dx * dy * dt`` to the node stores; a store that holds a
particle volume gives birth at its node (local mode) or, in channel mode
(``channel_area_threshold`` given), at the first channel node down the flow
receivers, the hillslope routing taking zero travel time. The component decides
what a birth is: a 2D column, or a stack of 3D particles (:meth:`GridRunoff.stacked_births`).
"""

import numpy as np

from landlab_sph.components import _checks as checks
from landlab_sph.engine.runoff import RunoffSource

__all__ = ["GridRunoff", "stack_volume"]


class GridRunoff:
    """The node stores of runoff on a raster grid, and their births.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid.
    node_kind : (nrows, ncols) int array
        Node kinds (:func:`landlab_sph.engine.nodes.classify_nodes`): runoff on
        walls is ignored, runoff reaching an outlet leaves at once.
    channel_area_threshold : float or None
        Drainage area [m^2] from which a node is a channel node (channel
        mode); None: local mode.
    particle_volume : float
        Water volume of each birth [m^3], > 0.
    seed : int or None
        Seed of the births' random positions
        (:meth:`~landlab_sph.engine.runoff.RunoffSource.jitter`).
    """

    def __init__(self, grid, node_kind, channel_area_threshold, particle_volume, seed):
        self._grid = grid
        self.threshold = checks.number("channel_area_threshold", channel_area_threshold, lo=0.0, lo_open=True,
                                       units="m**2", allow_none=True)
        volume = checks.number("runoff_particle_volume", particle_volume, lo=0.0, lo_open=True, units="m**3")
        at_node = grid.at_node
        # routing fields a FlowAccumulator left on the grid are the user's; else ours
        self.own_routing = not ("flow__receiver_node" in at_node and "drainage_area" in at_node)
        routing = {}
        if self.threshold is not None:
            routing = dict(zip(("receiver", "is_channel"), self._routing()))
        self.source = RunoffSource(grid.number_of_nodes, float(grid.dx) * float(grid.dy), volume,
                                   node_kind=np.asarray(node_kind).ravel(), seed=seed, **routing)
        self._z_routed = np.array(at_node["topographic__elevation"], dtype=float)

    def _routing(self):
        from landlab_sph.job.dem import channel_routing

        return channel_routing(self._grid, self.threshold, recompute=self.own_routing)

    def reroute(self):
        """After the bed changed: new channel routing; stored runoff follows it."""
        self._z_routed = np.array(self._grid.at_node["topographic__elevation"], dtype=float)
        if self.threshold is not None:
            self.source.reroute(*self._routing())

    def follow_bed(self):
        """:meth:`reroute` if the bed changed since the last routing."""
        if not np.array_equal(self._grid.at_node["topographic__elevation"], self._z_routed):
            self.reroute()

    def step(self, dt):
        """The runoff of ``dt`` [s] into the node stores (none without
        ``water__unit_flux_in``); returns the nodes and volumes [m^3] of the
        births (of full stores: water given to them is born without runoff too)."""
        if "water__unit_flux_in" not in self._grid.at_node:
            return self.source.step(np.zeros(self._grid.number_of_nodes), dt)
        return self.source.step(self._grid.at_node["water__unit_flux_in"], dt)

    def column_births(self, dt, record, node_kind):
        """The runoff of ``dt`` [s] into the node stores (:meth:`step`) and its births as 2D columns: positions
        x, y [m], uniform random in their node's cell, and volumes [m^3]. The runoff reaching the cells behind
        the outlet gauge goes to ``record`` (:meth:`landlab_sph.surface.hydrograph.GaugeRecord.runoff_into_zone`)."""
        nodes, volumes = self.step(dt)
        dx, dy = float(self._grid.dx), float(self._grid.dy)
        if "water__unit_flux_in" in self._grid.at_node:
            record.runoff_into_zone(self._grid.at_node["water__unit_flux_in"], self.source.target, node_kind, dx, dy,
                                    dt)
        if nodes.size == 0:
            return np.zeros(0), np.zeros(0), volumes
        ox, oy = self.source.jitter(nodes, dx, dy)
        return self._grid.x_of_node[nodes] + ox, self._grid.y_of_node[nodes] + oy, volumes

    def stacked_births(self, dt, spacing, bed_at, water_top):
        """The runoff of ``dt`` [s] into the node stores (:meth:`step`) and its births as 3D particles.

        A birth of volume k s^3 at a node (``s`` = ``spacing`` [m]) is k
        particles on the cell's lattice of spacing s, ``max(int(dx / s), 1) x
        max(int(dy / s), 1)`` columns (jittered by up to 0.05 s,
        :meth:`~landlab_sph.engine.runoff.RunoffSource.jitter`), in layers of
        s stacked on the water already over the node or on the bed: the
        lowest layer at ``max(b + s/2, top + s)``, with ``b = bed_at(x, y)``
        [m] the bed under the particle and ``top = water_top()[node]`` [m] the
        highest particle over the node (-inf where dry; called only if there are births).

        Returns
        -------
        (n, 3) float array
            Positions [m] of the new particles, node by node.
        """
        nodes, volumes = self.step(dt)
        if nodes.size == 0:
            return np.zeros((0, 3))
        s = spacing
        dx, dy = float(self._grid.dx), float(self._grid.dy)
        per_birth = int(round(volumes[0] / s**3))
        count = np.bincount(nodes, minlength=self._grid.number_of_nodes) * per_birth
        nodes = np.repeat(np.arange(count.size), count)
        k = np.arange(nodes.size) - np.repeat(np.cumsum(count) - count, count)
        nx = max(int(dx / s), 1)
        ny = max(int(dy / s), 1)
        ix, iy, layer = k % nx, (k // nx) % ny, k // (nx * ny)
        ox, oy = self.source.jitter(nodes, s, s, spread=0.1)
        x = self._grid.x_of_node[nodes] + ((ix + 0.5) / nx - 0.5) * dx + ox
        y = self._grid.y_of_node[nodes] + ((iy + 0.5) / ny - 0.5) * dy + oy
        z = np.maximum(bed_at(x, y) + 0.5 * s, water_top()[nodes] + s) + layer * s
        return np.column_stack([x, y, z])

    def get_state(self):
        """The source's state, who owns the routing and the bed it was made
        for [m] (for checkpoints and failed steps)."""
        return {**self.source.get_state(), "own_routing": self.own_routing, "bed_routed": self._z_routed.copy()}

    def set_state(self, state):
        """Restore a :meth:`get_state`."""
        self.own_routing = bool(state["own_routing"])
        self._z_routed = np.array(state["bed_routed"], dtype=float)
        self.source.set_state(state)


def stack_volume(volume, particle_volume):
    """The water of one 3D runoff birth [m^3]: ``volume`` (checked as ``runoff_particle_volume``),
    a whole number of particle volumes ``particle_volume`` [m^3]; None: one particle.

    Raises
    ------
    ValueError
        If ``volume`` is not a number > 0 or not a whole number of particle volumes.
    """
    if volume is None:
        return particle_volume
    volume = checks.number("runoff_particle_volume", volume, lo=0.0, lo_open=True, units="m**3")
    count = round(volume / particle_volume)
    if count < 1 or abs(count * particle_volume - volume) > 1e-9 * volume:
        raise ValueError(
            f"runoff_particle_volume: expected a whole number of particle volumes s^3 = {particle_volume!r} m^3, "
            f"got {volume!r}"
        )
    return count * particle_volume
