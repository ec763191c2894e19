"""Node kinds: what each raster node's cell is to the particles.

Both models read Landlab's ``status_at_node`` through :func:`classify_nodes`
into one (nrows, ncols) int8 raster of kinds:

* ``OPEN`` (0) -- water moves over the bed of the cell (CORE nodes);
* ``WALL`` (1) -- a vertical wall filling the cell at every height (CLOSED nodes);
* ``OUTLET`` (2) -- an open boundary: a particle entering the cell leaves the
  model and is counted as removed (FIXED_VALUE and FIXED_GRADIENT nodes);
* ``OUTSIDE`` (3) -- beyond the outermost cells (returned by point queries only).

Every node owns the ``dx`` by ``dy`` cell centred on it; :func:`cell_of`,
:func:`node_at` and :func:`nodes_at` say which cell holds a point (the raster's
lower-left node is at ``x0, y0``).

LOOPED (periodic) boundaries are not supported and are refused, as is a grid
with no open or outlet node (nothing for water to move over).

>>> import numpy as np
>>> kinds = classify_nodes(np.array([4, 4, 4, 4, 0, 1, 4, 4, 4]), (3, 3))
>>> kinds.tolist()
[[1, 1, 1], [1, 0, 2], [1, 1, 1]]
"""

import math

import numpy as np

from landlab_sph.engine._numba import jit, pjit, prange

__all__ = ["OPEN", "WALL", "OUTLET", "OUTSIDE", "classify_nodes", "cell_of", "node_at", "nodes_at", "nearest_nodes"]

OPEN = 0
WALL = 1
OUTLET = 2
OUTSIDE = 3

# Landlab's node status codes (landlab.NodeStatus), read as plain integers so
# that the engine needs no landlab import.
_CORE, _FIXED_VALUE, _FIXED_GRADIENT, _LOOPED, _CLOSED = 0, 1, 2, 3, 4


def classify_nodes(status_at_node, shape):
    """The (nrows, ncols) int8 raster of node kinds from Landlab node status.

    Raises ``ValueError`` naming ``status_at_node`` for LOOPED nodes and for a
    grid whose nodes are all CLOSED.
    """
    status = np.asarray(status_at_node).reshape(shape)
    if np.any(status == _LOOPED):
        raise ValueError("status_at_node: LOOPED (periodic) boundaries are not supported; use CLOSED or FIXED_VALUE")
    kind = np.full(shape, OPEN, dtype=np.int8)
    kind[status == _CLOSED] = WALL
    kind[(status == _FIXED_VALUE) | (status == _FIXED_GRADIENT)] = OUTLET
    if np.all(kind == WALL):
        raise ValueError("status_at_node: every node is CLOSED, there is no bed for water to move over")
    return kind


@jit
def cell_of(x, y, x0, y0, dx, dy):
    """Column and row ``(i, j)`` of the node cell that holds (x, y); may lie off the grid."""
    return int(math.floor((x - x0) / dx + 0.5)), int(math.floor((y - y0) / dy + 0.5))


@jit
def node_at(x, y, x0, y0, dx, dy, nrows, ncols):
    """Index of the node whose cell holds (x, y), or -1 off the grid."""
    i, j = cell_of(x, y, x0, y0, dx, dy)
    if i < 0 or i >= ncols or j < 0 or j >= nrows:
        return -1
    return j * ncols + i


@pjit
def nodes_at(x, y, x0, y0, dx, dy, nrows, ncols):
    """:func:`node_at` of arrays of points (int64; -1 off the grid)."""
    n = x.shape[0]
    out = np.empty(n, dtype=np.int64)
    for p in prange(n):
        out[p] = node_at(x[p], y[p], x0, y0, dx, dy, nrows, ncols)
    return out


def nearest_nodes(x, y, x0, y0, dx, dy, nrows, ncols):
    """:func:`nodes_at` of arrays of points, with points off the grid given the
    grid's nearest node (e.g. where a particle that left the domain left it).

    >>> nearest_nodes(np.array([0.4, -3.0, 9.0]), np.array([0.0, 1.2, 9.0]), 0.0, 0.0, 1.0, 1.0, 3, 4).tolist()
    [0, 4, 11]
    """
    i = np.clip(np.floor((np.asarray(x) - x0) / dx + 0.5), 0, ncols - 1).astype(np.int64)
    j = np.clip(np.floor((np.asarray(y) - y0) / dy + 0.5), 0, nrows - 1).astype(np.int64)
    return j * ncols + i
