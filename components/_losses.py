r"""Water that leaves the surface where it stands (infiltration, evaporation), on a Landlab grid.

:class:`StandingWaterLosses` holds a component's two loss rates of water depth
[m/s] -- each a number, an array at nodes or the name of a node field
(:class:`~landlab_sph.components._checks.NodeParameter`) -- and their
running totals [m^3]. Each :meth:`StandingWaterLosses.apply` over a step of
``dt`` takes from the runoff node stores
(:meth:`landlab_sph.engine.runoff.RunoffSource.lose`) and from the particle
columns (:func:`landlab_sph.surface.losses.column_losses`, at the rate of the
node under each particle).

:class:`SharedDepth` shares ``surface_water__depth`` with other components the
Landlab way (``inout``): it remembers the depth the component wrote at the end
of its last step, and at the start of the next one takes a decrease that
another component made (e.g. SoilInfiltrationGreenAmpt) from the columns over
the node (:func:`landlab_sph.surface.losses.column_takes`, the same loss of
water depth) and then from the node's runoff store
(:meth:`~landlab_sph.engine.runoff.RunoffSource.lose`), and puts an increase
into the node's runoff store (:meth:`~landlab_sph.engine.runoff.RunoffSource.give`),
to be born as particles like runoff.
"""

import numpy as np

from landlab_sph.components import _checks as checks
from landlab_sph.engine.nodes import nodes_at
from landlab_sph.surface.losses import column_losses, column_takes

__all__ = ["StandingWaterLosses", "SharedDepth"]

DEPTH = "surface_water__depth"


class StandingWaterLosses:
    """Infiltration and evaporation of a ShallowWaterSPH's water.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid.
    infiltration_rate, evaporation_rate : float, array_like or str
        Loss rates of water depth [m/s] (:class:`~landlab_sph.components._checks.NodeParameter`).
    """

    def __init__(self, grid, infiltration_rate, evaporation_rate):
        self._grid = grid
        self._rates = (checks.NodeParameter("infiltration_rate", infiltration_rate, grid, units="m/s"),
                       checks.NodeParameter("evaporation_rate", evaporation_rate, grid, units="m/s"))
        self.infiltrated = 0.0
        """Water infiltrated so far [m^3]."""
        self.evaporated = 0.0
        """Water evaporated so far [m^3]."""

    def apply(self, source, store, geometry, dt, ensure_depth):
        """Take the losses of ``dt`` [s] from the node stores of ``source`` and the
        particle ``store`` (its ``volume`` and ``depth`` columns, at the depths of the
        current positions: ``ensure_depth()`` makes them so, called only when columns lose).

        ``geometry`` is ``(x0, y0, dx, dy, nrows, ncols)``. Returns the boolean
        mask of the particles whose whole volume was lost (for the caller to
        remove, with what they carry), or None when nothing is lost.
        """
        f_node, e_node = (rate.at_node() for rate in self._rates)
        if not (np.any(f_node > 0.0) or np.any(e_node > 0.0)):
            return None
        inf, eva = source.lose(f_node, e_node, dt)
        self.infiltrated += inf
        self.evaporated += eva
        if len(store) == 0:
            return None
        ensure_depth()
        f, e = (rate.at_particles(store["x"], store["y"], geometry, v) for rate, v in zip(self._rates,
                                                                                          (f_node, e_node)))
        volume = store["volume"]
        inf, eva = column_losses(volume, store["depth"], f, e, dt)
        lost = inf + eva
        gone = lost >= volume
        self.infiltrated += float(np.sum(inf))
        self.evaporated += float(np.sum(eva))
        store["volume"] = np.where(gone, volume, volume - lost)  # the gone keep theirs until removed
        return gone

    def get_state(self):
        """The running totals, for checkpoints and failed steps."""
        return {"infiltrated": self.infiltrated, "evaporated": self.evaporated}

    def set_state(self, state):
        """Restore a :meth:`get_state`."""
        self.infiltrated = float(state["infiltrated"])
        self.evaporated = float(state["evaporated"])


class SharedDepth:
    r"""``surface_water__depth`` shared with the other components of a grid.

    After each step the component writes the depth and :meth:`remember` keeps
    a copy :math:`d^w`; at the start of the next step :meth:`exchange`
    compares the field :math:`d` with it. At an open node a decrease takes
    :math:`\Delta V_n = (d^w_n - d_n) \Delta x \Delta y` from the particle
    columns over the node (:func:`landlab_sph.surface.losses.column_takes`)
    and, for what they do not hold, from the node's runoff store; an increase
    puts :math:`(d_n - d^w_n) \Delta x \Delta y` into the node's runoff store,
    which gives birth to particles (routed as runoff in channel mode). Changes
    at closed and outlet nodes (which read 0) are ignored, and so is the part
    of a decrease that neither the columns nor the store hold. ``taken`` and
    ``given`` count the volumes [m^3] for the water budget. An untouched field
    (bitwise equal to the copy) changes nothing.

    Parameters
    ----------
    grid : RasterModelGrid
        The component's grid.
    is_open : (n_nodes,) bool array
        The open nodes, where the field's changes count.
    """

    def __init__(self, grid, is_open):
        self._grid = grid
        self._open = np.asarray(is_open, dtype=bool).ravel()
        self._cell_area = float(grid.dx) * float(grid.dy)
        self.written = None
        """The depth [m] the component wrote last (None before it wrote one)."""
        self.taken = 0.0
        """Water taken by decreases of the field so far [m^3]."""
        self.given = 0.0
        """Water given by increases of the field so far [m^3]."""

    def remember(self):
        """Keep the field as the component just wrote it."""
        self.written = np.array(self._grid.at_node[DEPTH], dtype=float)

    def changed(self):
        """Whether the field differs from what the component wrote."""
        return self.written is not None and not np.array_equal(self._grid.at_node[DEPTH], self.written)

    def exchange(self, source, store, geometry, ensure_depth):
        """Honour the field's changes since :meth:`remember`.

        ``source`` is the :class:`~landlab_sph.engine.runoff.RunoffSource`,
        ``store`` the particles (``x``, ``y``, ``volume``, ``depth``),
        ``geometry`` ``(x0, y0, dx, dy, nrows, ncols)`` and ``ensure_depth()``
        makes the store's depths those of its positions (called only when
        columns must give water). Returns the boolean mask of the particles
        whose whole volume was taken (for the caller to remove, with what they
        carry), or None when no particle changed.
        """
        if not self.changed():
            return None
        change = np.where(self._open, self._grid.at_node[DEPTH] - self.written, 0.0) * self._cell_area
        demand = np.maximum(-change, 0.0)
        gone = None
        if np.any(demand > 0.0):
            short = demand
            if len(store):
                ensure_depth()
                volume = store["volume"]
                taken, short = column_takes(volume, store["depth"], nodes_at(store["x"], store["y"], *geometry),
                                            demand)
                gone = taken >= volume
                store["volume"] = np.where(gone, volume, volume - taken)  # the gone keep theirs until removed
                self.taken += float(np.sum(taken))
            if np.any(short > 0.0):
                from_store, _ = source.lose(short / self._cell_area, 0.0, 1.0)
                self.taken += from_store
        gain = np.maximum(change, 0.0)
        if np.any(gain > 0.0):
            self.given += source.give(gain)
        return gone

    def get_state(self):
        """The totals and the depth last written, for checkpoints and failed steps."""
        return {"taken": self.taken, "given": self.given,
                "written": None if self.written is None else self.written.copy()}

    def set_state(self, state):
        """Restore a :meth:`get_state`."""
        self.taken = float(state["taken"])
        self.given = float(state["given"])
        self.written = None if state["written"] is None else np.array(state["written"], dtype=float)
