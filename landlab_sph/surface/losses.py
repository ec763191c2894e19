r"""Water that leaves the surface where it stands: infiltration and evaporation.

A particle of the 2D model is a column of volume :math:`V_i` [m^3] and
vertical depth :math:`d_i` [m]; it covers the horizontal area
:math:`A_i = V_i / d_i` [m^2], and the areas of the particles of a body of
water add up to its wet area (the SPH partition of unity,
:math:`\sum_j (V_j / d_j) W_{ij} \approx 1`). A loss of water depth at the rate
:math:`f_i` (infiltration) plus :math:`e_i` (evaporation) [m/s] over
:math:`\Delta t` takes from the column

.. math:: \Delta V_i = \min\left(V_i,\; (f_i + e_i)\, A_i\, \Delta t\right),

shared between the two in proportion to their rates. A column that loses all
its volume is gone. Over a still pond of depth :math:`d` the free surface then
falls at exactly :math:`f + e` while :math:`d > 0`.

Water taken by someone else (another component lowering the water depth at a
node, :func:`column_takes`) leaves the columns over the node the same way: a
drop of depth uniform over the node's wet area, so column :math:`i` over node
:math:`n` gives :math:`\Delta V_n A_i / \sum_{j \in n} A_j`.
"""

import numpy as np

__all__ = ["column_losses", "column_takes"]


def column_losses(volume, depth, infiltration, evaporation, dt):
    r"""Volumes [m^3] that infiltrate and evaporate from each column in ``dt``.

    Parameters
    ----------
    volume, depth : (n,) arrays
        Column volumes [m^3] and vertical SPH depths [m] (> 0).
    infiltration, evaporation : float or (n,) arrays
        Loss rates of water depth at the columns [m/s], >= 0.
    dt : float
        Duration [s], >= 0.

    Returns
    -------
    infiltrated, evaporated : (n,) arrays
        :math:`\Delta V_i` split in proportion to the rates; their sum never
        exceeds ``volume`` (and equals it exactly where the column is used up).

    Examples
    --------
    A column of 1 m^3 over 10 m^2 (0.1 m deep) losing 1 mm/s for 20 s loses
    0.2 m^3, 3/4 of it to infiltration:

    >>> f, e = column_losses(np.array([1.0]), np.array([0.1]), 0.75e-3, 0.25e-3, 20.0)
    >>> round(float(f[0]), 12), round(float(e[0]), 12)
    (0.15, 0.05)
    """
    volume = np.asarray(volume, dtype=float)
    f = np.broadcast_to(np.asarray(infiltration, dtype=float), volume.shape)
    e = np.broadcast_to(np.asarray(evaporation, dtype=float), volume.shape)
    rate = f + e
    demand = rate * (volume / np.asarray(depth, dtype=float)) * dt
    lost = np.where(demand >= volume, volume, demand)
    share = np.divide(f, rate, out=np.zeros_like(volume), where=rate > 0.0)
    infiltrated = lost * share
    return infiltrated, lost - infiltrated


def column_takes(volume, depth, node, demand):
    r"""Volumes [m^3] taken from the columns over each node to meet a demand per node.

    Node :math:`n` asks for :math:`\Delta V_n` (e.g. another component lowered
    the water depth there by :math:`\Delta d_n`: :math:`\Delta V_n = \Delta d_n
    \Delta x \Delta y`). First its columns lose it as a loss of water depth
    at the rate :math:`\Delta V_n / \sum_{j \in n} A_j` over 1 s
    (:func:`column_losses`), :math:`A_j = V_j / d_j` their areas, so that the
    columns' takes add up to :math:`\Delta V_n`; what columns too small for
    their share could not give (they are used up) is then taken from the
    others of the node in proportion to their remaining volumes. A node's
    columns give :math:`\min(\Delta V_n, \sum_{j \in n} V_j)`, to round-off.

    Parameters
    ----------
    volume, depth : (k,) arrays
        Column volumes [m^3] and vertical SPH depths [m] (> 0).
    node : (k,) int array
        The node under each column, in ``[0, n_nodes)``.
    demand : (n_nodes,) array
        Volume [m^3] to take at each node, >= 0.

    Returns
    -------
    taken : (k,) array
        The volume taken from each column [m^3], <= ``volume`` (equal where the
        column is used up).
    short : (n_nodes,) array
        The demand its columns could not meet [m^3], >= 0.

    Examples
    --------
    Two columns over node 0 (areas 1 and 3 m^2) give 0.4 m^3 as 0.1 and 0.3;
    node 1, asking for more than its one column holds, takes it all:

    >>> taken, short = column_takes(np.array([0.5, 0.6, 0.2]), np.array([0.5, 0.2, 0.1]),
    ...                             np.array([0, 0, 1]), np.array([0.4, 0.5]))
    >>> np.round(taken, 12).tolist(), np.round(short, 12).tolist()
    ([0.1, 0.3, 0.2], [0.0, 0.3])
    """
    volume = np.asarray(volume, dtype=float)
    depth = np.asarray(depth, dtype=float)
    node = np.asarray(node, dtype=np.int64)
    demand = np.asarray(demand, dtype=float)
    n_nodes = demand.size
    area = volume / depth
    wet_area = np.bincount(node, weights=area, minlength=n_nodes)
    drop = np.divide(demand, wet_area, out=np.zeros(n_nodes), where=wet_area > 0.0)
    taken, _ = column_losses(volume, depth, drop[node], 0.0, 1.0)
    short = np.maximum(demand - np.bincount(node, weights=taken, minlength=n_nodes), 0.0)
    left = volume - taken
    held = np.bincount(node, weights=left, minlength=n_nodes)
    if np.any((short > 0.0) & (held > 0.0)):  # columns used up by their share: the rest from the others, by volume
        fraction = np.minimum(np.divide(short, held, out=np.zeros(n_nodes), where=held > 0.0), 1.0)
        f = fraction[node]
        taken = np.where(f >= 1.0, volume, taken + left * f)
        short = np.where(held > 0.0, np.where(fraction >= 1.0, np.maximum(short - held, 0.0), 0.0), short)
    return taken, short
