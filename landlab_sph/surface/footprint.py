r"""Where a particle's bed exchange lands on the raster: its kernel footprint.

A depth-averaged SPH particle is a column of water spread over the bed by its
kernel: the depth field is :math:`d(x) = \sum_j V_j W(|x - x_j|, h_j)`. Its
erosion and deposition act on the same footprint, so they are shared among the
open nodes n within its kernel's reach with the normalised weights

.. math:: w_{in} = \frac{W(|x_i - x_n|, \ell_i)}{\sum_m W(|x_i - x_m|, \ell_i)},
          \qquad \ell_i = \max(h_i, \Delta / \sqrt 2),

(:math:`\Delta` the larger node spacing; the floor keeps at least the nearest
node inside the support :math:`2\ell_i` of a particle smaller than a cell, whose
exchange then goes mostly to that node). The weights of a particle sum to 1, so
sharing conserves every volume exactly. Compared with giving all of it to the
node under the particle, the bed follows the water's footprint instead of
being dug into grid-scale pits by particles wider than a cell.

Engine layer: numpy and numba only. The weights are computed in parallel (each
particle writes its own entries); the sums over particles scatter into node
arrays, so they run serially (results do not depend on the thread count).

>>> import numpy as np
>>> open_node = np.ones(9, dtype=bool)
>>> fp = footprint(np.array([1.0]), np.array([1.0]), np.array([1.5]), open_node, 0.0, 0.0, 1.0, 1.0, 3, 3, 0)
>>> w = share(fp, np.array([2.0]), 9)
>>> round(float(w.sum()), 12), int(np.argmax(w))
(2.0, 4)
"""

import math

import numpy as np

from landlab_sph.engine._numba import jit, jit_inline, pjit, prange
from landlab_sph.engine.kernels import CUBIC, SUPPORT, WENDLAND, kernel_w
from landlab_sph.engine.nodes import cell_of as _node

__all__ = ["footprint", "share", "kept_fraction", "share_limited", "node_mean"]


@jit_inline
def _particle_footprint(i, x, y, h, open_node, x0, y0, dx, dy, nx, ny, kind, nearest, floor, box, first, node,
                        weight, kernel):
    """Particle i's entries of :func:`footprint` from ``first[i]``; returns their end.

    The kernel is evaluated at unit smoothing length, :math:`W(r, \\ell) = \\ell^{-2} W(r/\\ell, 1)`,
    and only at nodes inside the support (squared distances first): the box of the support
    holds about 4/pi as many nodes as the disc."""
    ell = max(h[i], floor)
    inv = 1.0 / ell
    scale = inv * inv
    reach2 = (SUPPORT * ell) ** 2
    k = first[i]
    if nearest:  # the node under the particle, if open, is the nearest open node
        ii, jj = _node(x[i], y[i], x0, y0, dx, dy)
        if 0 <= ii < nx and 0 <= jj < ny and open_node[jj * nx + ii]:
            node[k] = jj * nx + ii
            r = math.hypot(x[i] - (x0 + ii * dx), y[i] - (y0 + jj * dy))
            kernel[k] = kernel_w(kind, r * inv, 1.0, 2) * scale
            weight[k] = 1.0
            return k + 1
    total = 0.0
    closest = np.inf
    for jj in range(box[i, 2], box[i, 3] + 1):
        ry = y[i] - (y0 + jj * dy)
        ry2 = ry * ry
        for ii in range(box[i, 0], box[i, 1] + 1):
            rx = x[i] - (x0 + ii * dx)
            r2 = rx * rx + ry2
            if r2 >= reach2:
                continue
            m = jj * nx + ii
            if not open_node[m]:
                continue
            r = math.sqrt(r2)
            w = kernel_w(kind, r * inv, 1.0, 2) * scale
            if w <= 0.0:
                continue
            if not nearest:
                node[k] = m
                kernel[k] = w
                total += w
                k += 1
            elif r < closest:  # the one entry is the closest so far
                closest = r
                node[k] = m
                kernel[k] = w
                total = w
    if nearest and total > 0.0:
        weight[k] = 1.0
        k += 1
    if total == 0.0:  # no open node in reach (a particle against walls): the nearest
        ii, jj = _node(x[i], y[i], x0, y0, dx, dy)
        node[k] = min(max(jj, 0), ny - 1) * nx + min(max(ii, 0), nx - 1)
        kernel[k] = 1e-300  # counts in node means only where nothing else reaches
        weight[k] = 1.0
        k += 1
    elif not nearest:
        for p in range(first[i], k):
            weight[p] = kernel[p] / total
    return k


@pjit
def footprint(x, y, h, open_node, x0, y0, dx, dy, nx, ny, kind, nearest=False):
    r"""The open nodes within reach of each particle and their weights.

    With ``nearest``, each particle's footprint is one node, the nearest open
    node in reach (the node under the particle unless that is a wall or an
    outlet), with weight 1: all of its exchange goes there.

    Parameters
    ----------
    x, y, h : ndarray (n,)
        Particle positions and smoothing lengths [m].
    open_node : ndarray of bool (nx * ny,)
        Nodes whose bed may change (not walls, not outlets).
    x0, y0, dx, dy : float
        Position of node 0 and the node spacings [m].
    nx, ny : int
        Nodes per row and rows.
    kind : int
        Kernel code (:func:`landlab_sph.engine.kernels.kernel_code`).
    nearest : bool
        One node per particle (weight 1) instead of the kernel footprint.

    Returns
    -------
    first, end : ndarray of int (n,)
        Entries ``first[i]:end[i]`` belong to particle i.
    node : ndarray of int
        The node of each entry.
    weight : ndarray
        :math:`w_{in}` (summing to 1 per particle).
    kernel : ndarray
        The unnormalised :math:`W(|x_i - x_n|, \ell_i)` [1/m^2].
    """
    n = x.shape[0]
    floor = max(dx, dy) / math.sqrt(2.0)
    box = np.empty((n, 4), dtype=np.int64)
    first = np.zeros(n, dtype=np.int64)
    end = np.empty(n, dtype=np.int64)
    size = 0
    for i in range(n):  # the node box of each particle's support, and its slots
        reach = SUPPORT * max(h[i], floor)
        box[i, 0] = max(int(math.ceil((x[i] - reach - x0) / dx)), 0)
        box[i, 1] = min(int(math.floor((x[i] + reach - x0) / dx)), nx - 1)
        box[i, 2] = max(int(math.ceil((y[i] - reach - y0) / dy)), 0)
        box[i, 3] = min(int(math.floor((y[i] + reach - y0) / dy)), ny - 1)
        first[i] = size
        size += max(box[i, 1] - box[i, 0] + 1, 0) * max(box[i, 3] - box[i, 2] + 1, 0) + 1
    node = np.empty(size, dtype=np.int64)
    weight = np.empty(size)
    kernel = np.empty(size)
    for i in prange(n):  # each particle writes only its own slots
        # one call per kernel, each with a constant code (see landlab_sph.engine._numba.jit_inline)
        if kind == WENDLAND:
            end[i] = _particle_footprint(i, x, y, h, open_node, x0, y0, dx, dy, nx, ny, WENDLAND, nearest, floor,
                                         box, first, node, weight, kernel)
        else:
            end[i] = _particle_footprint(i, x, y, h, open_node, x0, y0, dx, dy, nx, ny, CUBIC, nearest, floor,
                                         box, first, node, weight, kernel)
    return first, end, node, weight, kernel


@jit
def share(fp, value, n_nodes):
    """Node sums of the particles' ``value`` shared by their footprints ``fp``."""
    first, end, node, weight, _ = fp
    out = np.zeros(n_nodes)
    for i in range(value.shape[0]):
        for p in range(first[i], end[i]):
            out[node[p]] += weight[p] * value[i]
    return out


@jit
def kept_fraction(fp, scale_at_node):
    r"""Each particle's share that nodes keep when node n takes only
    ``scale_at_node[n]`` of what is offered: :math:`\sum_n w_{in} s_n` [-]."""
    first, end, node, weight, _ = fp
    n = first.shape[0]
    kept = np.zeros(n)
    for i in range(n):
        for p in range(first[i], end[i]):
            kept[i] += weight[p] * scale_at_node[node[p]]
    return kept


@jit
def share_limited(fp, value, scale_at_node, n_nodes):
    r"""Node sums of ``value`` shared in proportion to :math:`w_{in} s_n`
    (normalised per particle), so a node with scale 0 receives nothing; a
    particle whose nodes all have scale 0 must have value 0."""
    first, end, node, weight, _ = fp
    out = np.zeros(n_nodes)
    for i in range(value.shape[0]):
        total = 0.0
        for p in range(first[i], end[i]):
            total += weight[p] * scale_at_node[node[p]]
        if total > 0.0:
            for p in range(first[i], end[i]):
                out[node[p]] += weight[p] * scale_at_node[node[p]] / total * value[i]
    return out


@jit
def node_mean(fp, value, n_nodes):
    r"""Kernel-weighted mean of the particles' ``value`` at each node reached,
    :math:`\sum_i W_{in} v_i / \sum_i W_{in}`; 0 where no particle reaches."""
    first, end, node, _, kernel = fp
    num = np.zeros(n_nodes)
    den = np.zeros(n_nodes)
    for i in range(value.shape[0]):
        for p in range(first[i], end[i]):
            num[node[p]] += kernel[p] * value[i]
            den[node[p]] += kernel[p]
    out = np.zeros(n_nodes)
    for m in range(n_nodes):
        if den[m] > 0.0:
            out[m] = num[m] / den[m]
    return out
