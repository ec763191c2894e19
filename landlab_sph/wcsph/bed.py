r"""The bed and walls of the 3D model on a raster, with the boundary particles laid on them.

:class:`Bed` holds one raster geometry (node kinds, lower-left node, spacing)
and the state of the boundary: the node elevations the particles were last
laid on, the bed with its walls filled, the height the walls reach and the
boundary particles (positions, whether they accept deposition, volumes, and
their cells for the pair search). The geometry itself is
:mod:`landlab_sph.wcsph.wcsph3d_boundary`'s.
"""

import numpy as np

from landlab_sph.engine.nodes import WALL
from landlab_sph.wcsph.wcsph3d_boundary import bed_elevation_array, drift_guarded, fill_closed, lay_boundary, near_bed

__all__ = ["Bed"]


class Bed:
    """The bed of a raster of nodes and its boundary particles.

    Parameters
    ----------
    node_kind : (nrows, ncols) int array
        Node kinds (:mod:`landlab_sph.engine.nodes`: OPEN, WALL, OUTLET).
    x0, y0 : float
        Lower-left node [m].
    dx, dy : float
        Node spacing [m].
    spacing : float
        Particle spacing s [m]: the boundary lattice and the volume s^3 of a boundary particle.
    layers : int
        Layers of boundary particles under the bed (``ceil(2h / s)`` fills the kernel support).
    headroom : float
        Height [m] of the walls above the highest bed or water when :meth:`lay` is given no top.
    cells : callable
        ``cells(positions) -> (order, cells)``: the sort and cells of the
        boundary particles for the pair search
        (:meth:`landlab_sph.wcsph.pair_tables.PairTables.boundary_cells`).

    Attributes
    ----------
    z : (nrows * ncols,) float array
        Node elevations [m] the particles were laid on.
    filled : (nrows, ncols) float array
        The bed with substitute elevations at the walls
        (:func:`~landlab_sph.wcsph.wcsph3d_boundary.fill_closed`) [m].
    top : float
        Height [m] the walls reach.
    positions : (nb, 3) float array
        Boundary particles [m], in the order of ``cells``.
    accepts : (nb,) bool array
        Whether each boundary particle accepts deposition (not a wall's).
    volumes : (nb,) float array
        Their volumes s^3 [m^3].
    """

    def __init__(self, node_kind, x0, y0, dx, dy, spacing, layers, headroom, cells):
        self.kind = node_kind
        self.geometry = (float(x0), float(y0), float(dx), float(dy))
        self.spacing = spacing
        self.layers = layers
        self.headroom = headroom
        self._cells_of = cells
        self.top = -np.inf

    def lay(self, z, top=None, water_top=-np.inf):
        """Lay the boundary particles on the node elevations ``z`` [m] (checked), and the
        walls up to ``top`` [m] (default ``headroom`` above the highest open bed and ``water_top``)."""
        self.z = z.copy()
        self.filled = fill_closed(z.reshape(self.kind.shape), self.kind == WALL)
        if top is None:
            top = max(float(self.filled[self.kind != WALL].max()), water_top) + self.headroom
        self.top = top
        x0, y0, dx, dy = self.geometry
        bpos, accepts = lay_boundary(self.filled, self.kind, x0, y0, dx, dy, self.spacing, self.layers, self.top)
        order, self.cells = self._cells_of(bpos)
        self.positions = np.ascontiguousarray(bpos[order])
        self.accepts = np.ascontiguousarray(accepts[order])
        self.volumes = np.full(self.positions.shape[0], self.spacing**3)

    def elevation(self, x, y):
        """Bed elevation [m] under the points (x, y) [m] (walls filled)."""
        return bed_elevation_array(x, y, self.filled, *self.geometry)

    def node_of(self, pos, vel):
        """The node whose cell holds each particle at ``pos`` (n, 3) [m]."""
        return near_bed(pos, vel, self.filled, *self.geometry, 0.0)[2]

    def columns(self, pos, vel, volume):
        """Water volume [m^3] over each node's cell, and the speed [m/s] of its
        volume-averaged horizontal velocity (0 where it is dry), of particles
        at ``pos`` (n, 3) [m] with velocities ``vel`` (n, 3) [m/s] and of volume ``volume`` [m^3] each."""
        n_nodes = self.kind.size
        if pos.shape[0]:
            node = self.node_of(pos, vel)
            water = np.bincount(node, minlength=n_nodes) * volume
            qx = np.bincount(node, vel[:, 0], minlength=n_nodes) * volume
            qy = np.bincount(node, vel[:, 1], minlength=n_nodes) * volume
        else:
            water = qx = qy = np.zeros(n_nodes)
        return water, np.hypot(qx, qy) / np.where(water > 0.0, water, 1.0)

    def drift(self, pos, vel, dt):
        """Move the particles by ``vel dt`` in place, held out of the bed and the walls
        (:func:`~landlab_sph.wcsph.wcsph3d_boundary.drift_guarded`); returns its flags."""
        return drift_guarded(pos, vel, dt, self.filled, self.kind, *self.geometry)

    def lift(self, pos):
        """Put the particles at ``pos`` (n, 3) [m] that are below the bed half a spacing above
        it, in place (the bed rose under them); returns how many."""
        bed = self.elevation(pos[:, 0], pos[:, 1])
        low = pos[:, 2] < bed
        if low.any():
            pos[low, 2] = bed[low] + 0.5 * self.spacing
        return int(low.sum())
