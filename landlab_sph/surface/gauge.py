r"""Discharge through a line: a gauge that measures the SPH flow, not particles.

The volume flux of the depth-averaged water is the SPH interpolant

.. math:: \mathbf q(\mathbf x) = \sum_j V_j \mathbf v_j W(|\mathbf x - \mathbf x_j|, h_j)
          \quad [\mathrm{m^2/s}],

the depth field :math:`d(\mathbf x) = \sum_j V_j W(|\mathbf x - \mathbf x_j|, h_j)`
times the velocity. The discharge through a segment from :math:`\mathbf a` to
:math:`\mathbf b` (length L, unit tangent :math:`\mathbf t`, normal
:math:`\mathbf n = (t_y, -t_x)`, to the right of the direction a -> b) is

.. math:: Q = \int_0^L \mathbf q(\mathbf a + s \mathbf t) \cdot \mathbf n \, ds
          = \sum_j V_j (\mathbf v_j \cdot \mathbf n)\, I_j, \qquad
          I_j = \int_0^L W(|\mathbf a + s \mathbf t - \mathbf x_j|, h_j)\, ds
          \quad [\mathrm{m^3/s}],

positive for water crossing from left to right. :math:`I_j` is the integral
of particle j's kernel along its chord of the segment; it is computed by
Gauss-Legendre quadrature (:data:`GAUSS_POINTS` points per piece) on the chord
split at the foot of the perpendicular from :math:`\mathbf x_j` (where the
kernel's odd powers of r make the integrand non-smooth) and where the chord
crosses r = h (the cubic spline's joint), so the points are about h / 4
apart whatever each particle's h. The quadrature error of :math:`I_j` is below
1e-7 of its largest value (at offsets e < h / 20 from the line; less
elsewhere). Over a segment longer than the support that a particle crosses at
any offset e, :math:`\int I_j\, de = 1`: a particle
that crosses carries its whole volume through, whatever its path, so the
time integral of Q is the volume that crossed, smooth in time instead of in
steps of one particle's volume.

The gauges of the outlets (:func:`outlet_fence`) are the faces that fence off
the open cells within :func:`outlet_gauge_cells` cells of an outlet cell (even
at a corner). A particle is removed when it enters an outlet cell; the lines
are far enough inside that the kernels of the particles removed there (h up
to twice its starting value) mostly no longer reach back across them. Three
things move kernel volume across a line besides the flux: the change of each
particle's h (:func:`line_flux_terms`), and particles that appear (births) or
disappear (removal at an outlet) with their kernels across it
(:func:`kernel_beyond_lines`); counting all three, the time integral is the
water counted out plus the change of the water behind the lines as the SPH
depth field sees it (each particle's kernel volume on the outlets' side).
Splits and merges (volume kept, kernels moved by a fraction of h) and standing
water losses are not counted.

Engine layer: numpy and numba only. The sums run in parallel over particles
(each writes its own entry) and are added up serially: results do not depend
on the thread count.

>>> import numpy as np
>>> seg = np.array([[0.0, -10.0, 0.0, 10.0]])   # the line x = 0, normal +x
>>> e = np.linspace(-1.0, 1.0, 2001)           # offsets across it of a particle of h = 0.5
>>> I = chord_integrals(seg, e, np.zeros_like(e), np.full(e.size, 0.5), 0)[0]
>>> round(float(np.sum(I) * (e[1] - e[0])), 6)  # its whole volume crosses
1.0
"""

import math
from dataclasses import dataclass

import numpy as np

from landlab_sph.engine._numba import jit, jit_inline, pjit, prange
from landlab_sph.engine.kernels import SUPPORT, kernel_w
from landlab_sph.engine.nodes import OPEN, OUTLET

__all__ = ["GAUSS_POINTS", "chord_integrals", "line_flux_terms", "line_discharges", "kernel_beyond_lines",
           "volume_moved_across", "smoothing_length_changes", "check_segments", "OutletFence", "outlet_fence",
           "outlet_gauge_cells", "JITTER_WINDOW", "hydrograph_jitter"]

GAUSS_POINTS = 8
"""Gauss-Legendre points per piece of a particle's chord (up to 4 pieces)."""

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(GAUSS_POINTS)
_NODES = 0.5 * (_NODES + 1.0)  # on [0, 1]
_WEIGHTS = 0.5 * _WEIGHTS


@jit_inline
def _piece(kind, s0, s1, e2, h):
    """Gauss-Legendre rule of :math:`\\int_{s_0}^{s_1} W(\\sqrt{e^2 + s^2}, h) ds`."""
    if s1 <= s0:
        return 0.0
    width = s1 - s0
    total = 0.0
    for k in range(GAUSS_POINTS):
        s = s0 + _NODES[k] * width
        total += _WEIGHTS[k] * kernel_w(kind, math.sqrt(e2 + s * s), h, 2)
    return total * width


@jit_inline
def _chord(kind, ex, ey, tx, ty, length, h):
    r""":math:`\int_0^L W(|\mathbf a + s \mathbf t - \mathbf x_j|, h)\, ds` [1/m]
    with :math:`(e_x, e_y) = \mathbf x_j - \mathbf a`: the chord in coordinates
    centred on the foot of the perpendicular, split there and at r = h."""
    foot = ex * tx + ey * ty  # along the line, from a
    off = ex * ty - ey * tx  # across
    e2 = off * off
    reach = SUPPORT * h
    if e2 >= reach * reach:
        return 0.0
    half = math.sqrt(reach * reach - e2)
    lo = max(-foot, -half)  # the chord within the segment, relative to the foot
    hi = min(length - foot, half)
    if hi <= lo:
        return 0.0
    inner = math.sqrt(h * h - e2) if e2 < h * h else 0.0
    # pieces [lo, -inner], [-inner, 0], [0, inner], [inner, hi], each clipped to [lo, hi]
    total = 0.0
    cuts = (-half, -inner, 0.0, inner, half)
    for p in range(4):
        a = max(cuts[p], lo)
        b = min(cuts[p + 1], hi)
        if b > a:
            # W depends on |s|: integrate |s| over [a, b] of one sign
            if b <= 0.0:
                total += _piece(kind, -b, -a, e2, h)
            else:
                total += _piece(kind, a, b, e2, h)
    return total


@pjit
def chord_integrals(segments, x, y, h, kind):
    r"""The kernel integrals :math:`I_{sj}` [1/m] of each particle j along each
    segment s (``segments`` (m, 4): x0, y0, x1, y1 [m]); shape (m, n)."""
    m = segments.shape[0]
    n = x.shape[0]
    out = np.zeros((m, n))
    for s in range(m):
        ax, ay = segments[s, 0], segments[s, 1]
        length = math.hypot(segments[s, 2] - ax, segments[s, 3] - ay)
        tx, ty = (segments[s, 2] - ax) / length, (segments[s, 3] - ay) / length
        for j in prange(n):
            out[s, j] = _chord(kind, x[j] - ax, y[j] - ay, tx, ty, length, h[j])
    return out


@pjit
def line_flux_terms(segments, x, y, vol, h, vx, vy, dh, kind):
    r"""The two terms of the volume through each segment: the flux
    :math:`\sum_j V_j (\mathbf v_j \cdot \mathbf n) I_{sj}` [m^3/s] and the
    shift :math:`\sum_j V_j I_{sj} e_{sj} \Delta h_j / h_j` [m^3] of a change
    :math:`\Delta h_j` of the smoothing lengths, :math:`e_{sj}` the offset of
    particle j from the segment's line towards its normal [m].

    The volume of particle j's kernel on the normal side of a line (or in a
    region whose other edges its support does not reach), F_j, moves with the
    particle, :math:`\partial F_j / \partial t = (\mathbf v_j \cdot \mathbf n) I_{sj}`,
    and with its smoothing length: :math:`W = h^{-2} w(r/h)` gives
    :math:`\partial_h W = -h^{-1} \nabla \cdot ((\mathbf x - \mathbf x_j) W)`,
    so by the divergence theorem :math:`\partial F_j / \partial h_j = -e_{sj} I_{sj} / h_j`
    (the whole segment, not only an infinite line). A thinning particle
    (h growing) spreads its kernel back across the line: without the shift,
    the flux alone misses that volume. Returns an (m, 2) array.
    """
    m = segments.shape[0]
    n = x.shape[0]
    out = np.zeros((m, 2))
    flux = np.zeros(n)
    shift = np.zeros(n)
    for s in range(m):
        ax, ay = segments[s, 0], segments[s, 1]
        length = math.hypot(segments[s, 2] - ax, segments[s, 3] - ay)
        tx, ty = (segments[s, 2] - ax) / length, (segments[s, 3] - ay) / length
        for j in prange(n):
            flux[j] = 0.0
            shift[j] = 0.0
            un = vx[j] * ty - vy[j] * tx
            if vol[j] != 0.0 and (un != 0.0 or dh[j] != 0.0):
                ex, ey = x[j] - ax, y[j] - ay
                weight = vol[j] * _chord(kind, ex, ey, tx, ty, length, h[j])
                flux[j] = weight * un
                shift[j] = weight * (ex * ty - ey * tx) * dh[j] / h[j]
        total_flux = 0.0
        total_shift = 0.0
        for j in range(n):  # serial: the same sum at any thread count
            total_flux += flux[j]
            total_shift += shift[j]
        out[s, 0] = total_flux
        out[s, 1] = total_shift
    return out


@jit_inline
def _mass_within(kind, r, h):
    r""":math:`M(r) = 2\pi \int_0^r W(\rho, h) \rho\, d\rho`, the part of a
    kernel within r (Gauss-Legendre on [0, min(r, h)] and [h, r], exact for
    both kernels' piecewise polynomials)."""
    reach = SUPPORT * h
    if r >= reach:
        return 1.0
    total = 0.0
    for p in range(2):
        a = 0.0 if p == 0 else h
        b = min(r, h) if p == 0 else r
        if b > a:
            width = b - a
            for k in range(GAUSS_POINTS):
                rho = a + _NODES[k] * width
                total += _WEIGHTS[k] * kernel_w(kind, rho, h, 2) * rho * width
    return 2.0 * math.pi * total


@jit_inline
def _beyond(kind, ex, ey, tx, ty, length, h):
    r"""Particle j's share of :math:`F_j - H_j` from one segment (see
    :func:`kernel_beyond_lines`), with :math:`(e_x, e_y) = \mathbf x_j - \mathbf a`:
    :math:`\frac{e}{2\pi} \int (M(r) - 1) / r^2 ds` over the chord within the
    support, the :math:`1/r^2` part by its arctangent."""
    foot = ex * tx + ey * ty
    off = ex * ty - ey * tx
    e2 = off * off
    reach = SUPPORT * h
    if e2 >= reach * reach or off == 0.0:
        return 0.0
    half = math.sqrt(reach * reach - e2)
    lo = max(-foot, -half)
    hi = min(length - foot, half)
    if hi <= lo:
        return 0.0
    inner = math.sqrt(h * h - e2) if e2 < h * h else 0.0
    cuts = (-half, -inner, 0.0, inner, half)
    total = 0.0
    for p in range(4):
        a = max(cuts[p], lo)
        b = min(cuts[p + 1], hi)
        if b > a:
            width = b - a
            for k in range(GAUSS_POINTS):
                s = a + _NODES[k] * width
                r2 = e2 + s * s
                total += _WEIGHTS[k] * _mass_within(kind, math.sqrt(r2), h) / r2 * width
    return (off * total - (math.atan(hi / off) - math.atan(lo / off))) / (2.0 * math.pi)


@pjit
def kernel_beyond_lines(segments, x, y, h, kind):
    r""":math:`C_j = F_j - H_j` of each particle: F_j the part of its kernel
    on the normal side of the segments, H_j whether its centre is there (1 or
    0), for segments that bound a region (with boundaries its support does
    not reach). By the divergence theorem with
    :math:`\mathbf G = (\mathbf x - \mathbf x_j) M(r) / (2\pi r^2)`
    (:math:`\nabla \cdot \mathbf G = W`),

    .. math:: C_j = \sum_s \frac{e_{sj}}{2\pi} \int_s \frac{M(r) - 1}{r^2} ds,

    :math:`e_{sj}` the offset of particle j from segment s towards its normal,
    M(r) the part of the kernel within r. A particle that appears (a birth)
    or disappears (removed at an outlet) with its kernel across a gauge line
    moves :math:`V_j C_j` across it without crossing it. Returns each
    segment's share, shape (m, n) (C_j is the sum over the segments)."""
    m = segments.shape[0]
    n = x.shape[0]
    out = np.zeros((m, n))
    for s in range(m):
        ax, ay = segments[s, 0], segments[s, 1]
        length = math.hypot(segments[s, 2] - ax, segments[s, 3] - ay)
        tx, ty = (segments[s, 2] - ax) / length, (segments[s, 3] - ay) / length
        for j in prange(n):
            out[s, j] = _beyond(kind, x[j] - ax, y[j] - ay, tx, ty, length, h[j])
    return out


def volume_moved_across(segments, x, y, vol, h, kind):
    r"""The volume [m^3] that particles appearing there (or, with the sign
    reversed, disappearing) move across each segment without crossing it:
    :math:`\sum_j V_j C_{sj}` (:func:`kernel_beyond_lines`); shape (m,)."""
    if np.size(x) == 0:
        return np.zeros(segments.shape[0])
    return kernel_beyond_lines(segments, x, y, h, kind) @ np.asarray(vol, dtype=float)


def line_discharges(segments, x, y, vol, h, vx, vy, kind):
    r"""Discharge :math:`Q_s = \sum_j V_j (\mathbf v_j \cdot \mathbf n_s) I_{sj}`
    [m^3/s] through each segment (the smoothing lengths held fixed; see
    :func:`line_flux_terms` for their change).

    Parameters
    ----------
    segments : ndarray (m, 4)
        x0, y0, x1, y1 of each segment [m] (length > 0); the normal
        :math:`\mathbf n = (t_y, -t_x)` points to the right of a -> b.
    x, y, vol, h, vx, vy : ndarray (n,)
        Positions [m], volumes [m^3], smoothing lengths [m] and velocities [m/s]
        of the particles (wall ghosts included, so that the depth field next
        to a wall is whole).
    kind : int
        Kernel code (:func:`landlab_sph.engine.kernels.kernel_code`).

    Returns
    -------
    ndarray (m,)
        The discharge through each segment [m^3/s].
    """
    return line_flux_terms(segments, x, y, vol, h, vx, vy, np.zeros(np.shape(x)), kind)[:, 0].copy()


def smoothing_length_changes(ids_before, h_before, ids, h):
    """Change of the smoothing length [m] of each particle (ids ``ids``, now
    ``h``) since a state of ids ``ids_before`` and ``h_before``; 0 for a
    particle not in that state (born, split or merged since)."""
    ids_before = np.asarray(ids_before)
    order = np.argsort(ids_before, kind="stable")
    known = ids_before[order]
    out = np.zeros(np.shape(h))
    if known.size == 0:
        return out
    at = np.minimum(np.searchsorted(known, ids), known.size - 1)
    same = known[at] == ids
    out[same] = np.asarray(h)[same] - np.asarray(h_before)[order][at[same]]
    return out


def check_segments(gauges, name="gauges"):
    """``gauges`` as an (m, 4) array of x0, y0, x1, y1 [m].

    Accepts a sequence of segments ``[(x0, y0), (x1, y1)]`` (or of four
    numbers each). Raises ``ValueError`` naming ``name`` for anything else: a
    non-finite coordinate or a segment of zero length.
    """
    try:
        seg = np.array(gauges, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a list of segments [(x0, y0), (x1, y1)] in m") from None
    if seg.size == 0:
        return np.zeros((0, 4))
    if seg.ndim == 3 and seg.shape[1:] == (2, 2):
        seg = seg.reshape(-1, 4)
    if seg.ndim != 2 or seg.shape[1] != 4:
        raise ValueError(f"{name}: expected a list of segments [(x0, y0), (x1, y1)] in m, got shape {seg.shape}")
    if not np.all(np.isfinite(seg)):
        raise ValueError(f"{name}: expected finite coordinates [m]")
    short = np.flatnonzero(np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) == 0.0)
    if short.size:
        raise ValueError(f"{name}: segment {short[0]} has zero length")
    return np.ascontiguousarray(seg)


@dataclass(frozen=True)
class OutletFence:
    """The gauge lines of the outlets and what lies behind them.

    Attributes
    ----------
    segments : ndarray (m, 4)
        x0, y0, x1, y1 [m] of each gauge line, its normal (to the right of
        a -> b) pointing towards the outlets.
    zone : ndarray of bool (nrows, ncols)
        The open cells between the lines and the outlets (water there
        reaches an outlet without crossing a line).
    """

    segments: np.ndarray
    zone: np.ndarray


def _runs(mask):
    """Runs of True along the last axis of a 2D bool array: (row, first, end) each."""
    padded = np.pad(mask.astype(np.int8), ((0, 0), (1, 1)))
    step = np.diff(padded, axis=1)
    rows, starts = np.nonzero(step == 1)
    _, ends = np.nonzero(step == -1)
    return rows, starts, ends


def outlet_fence(node_kind, x0, y0, dx, dy, cells=1):
    r"""The gauge lines ``cells`` cells inside the outlets, from the node kinds.

    The *zone* is the set of open cells within ``cells`` cells of an outlet
    cell (``cells`` = 1: touching one, at a side or at a corner); the lines
    are the faces between zone cells and the other open cells, merged into
    straight segments, with normals into the zone.
    Every path of water from the open cells outside the zone to an outlet
    crosses them: a straight run of outlets on an edge gets a line one cell
    inside its inner faces, one cell longer at each end, closed by short
    faces down to the walls beside the outlets; an outlet corner gets two
    lines meeting at the corner of the zone. Where the zone is every open cell
    (a grid a few cells wide), the lines are the faces of the outlet cells
    themselves and the zone is empty.

    Parameters
    ----------
    node_kind : ndarray of int (nrows, ncols)
        Node kinds (:func:`landlab_sph.engine.nodes.classify_nodes`).
    x0, y0, dx, dy : float
        Position of node 0 and the node spacings [m].
    cells : int, optional
        How far inside the outlets the lines are [cells], >= 1.

    Returns
    -------
    OutletFence

    Examples
    --------
    An outlet at the middle node of the bottom edge of a 5 x 7 box of walls:

    >>> import numpy as np
    >>> kind = np.ones((5, 7), dtype=np.int8); kind[1:-1, 1:-1] = 0; kind[0, 3] = 2
    >>> fence = outlet_fence(kind, 0.0, 0.0, 1.0, 1.0)
    >>> fence.segments.tolist()   # the two closing faces, then along the top of the zone
    [[1.5, 0.5, 1.5, 1.5], [4.5, 1.5, 4.5, 0.5], [1.5, 1.5, 4.5, 1.5]]
    >>> np.argwhere(fence.zone).tolist()
    [[1, 2], [1, 3], [1, 4]]
    """
    kind = np.asarray(node_kind)
    ny, nx = kind.shape
    open_ = kind == OPEN
    outlet = kind == OUTLET
    near = outlet
    for _ in range(int(cells)):  # grow by one cell, sides and corners
        padded = np.pad(near, 1)
        near = np.zeros_like(outlet)
        for dj in (-1, 0, 1):
            for di in (-1, 0, 1):
                near = near | padded[1 + dj:1 + dj + ny, 1 + di:1 + di + nx]
    zone = open_ & near
    outside = open_ & ~zone
    if not outside.any():  # the zone is all the water: gauge the outlet faces
        zone, outside = outlet, open_
    segments = []
    # faces between (j, i) and (j, i + 1); the zone on the right (+x) or the left
    for into_right in (True, False):
        a, b = (outside, zone) if into_right else (zone, outside)
        face = a[:, :-1] & b[:, 1:]  # face k sits at x0 + (k + 0.5) dx
        cols, first, end = _runs(face.T)
        for k, j0, j1 in zip(cols, first, end):
            x = x0 + (k + 0.5) * dx
            lo, hi = y0 + (j0 - 0.5) * dy, y0 + (j1 - 0.5) * dy
            # normal +x to the right of an upward segment
            segments.append((x, lo, x, hi) if into_right else (x, hi, x, lo))
    # faces between (j, i) and (j + 1, i); the zone above (+y) or below
    for into_above in (True, False):
        a, b = (outside, zone) if into_above else (zone, outside)
        face = a[:-1, :] & b[1:, :]  # face k sits at y0 + (k + 0.5) dy
        rows, first, end = _runs(face)
        for k, i0, i1 in zip(rows, first, end):
            y = y0 + (k + 0.5) * dy
            lo, hi = x0 + (i0 - 0.5) * dx, x0 + (i1 - 0.5) * dx
            # normal +y to the right of a segment going -x
            segments.append((hi, y, lo, y) if into_above else (lo, y, hi, y))
    seg = np.array(segments, dtype=float).reshape(-1, 4)
    if zone is outlet:
        zone = np.zeros_like(outlet)
    return OutletFence(segments=seg, zone=zone)



def outlet_gauge_cells(smoothing_length, spacing):
    r"""How many cells inside the outlets their gauge lines go: the support
    of a particle of twice the smoothing length ``smoothing_length`` [m] (a
    thinning particle's), :math:`\lceil 2 \cdot 2 h / \Delta \rceil`, at least 1,
    ``spacing`` the smaller node spacing [m]. Particles are removed in the
    outlet cells; beyond this their kernels do not reach back across the line.

    >>> outlet_gauge_cells(0.75, 1.0)   # the default h = 1.5 x half a cell
    3
    """
    return max(1, int(math.ceil(2.0 * SUPPORT * smoothing_length / spacing - 1e-9)))


JITTER_WINDOW = 11
"""Samples of the local quadratic trend that :func:`hydrograph_jitter` takes out."""


def hydrograph_jitter(discharge, window=JITTER_WINDOW):
    r"""Step-to-step jitter of a hydrograph, as a fraction of its peak: the
    standard deviation of the first difference of :math:`Q - \bar Q`, over
    :math:`\max Q`, where :math:`\bar Q` is the hydrograph's own smooth trend,
    a least-squares quadratic over ``window`` samples about each sample (a
    Savitzky-Golay filter; the first and last half windows take the fit of the
    window at their end). A hydrograph that rises or falls smoothly has no
    jitter on this measure, whatever its slope (the first difference of Q
    alone would count a steep rise as jitter).

    >>> t = np.arange(100.0)
    >>> print(f"{hydrograph_jitter(3.0 * (1.0 - np.exp(-t / 15.0))):.1e}")   # a smooth rise in 15 steps
    1.9e-04
    >>> print(f"{np.std(np.diff(3.0 * (1.0 - np.exp(-t / 15.0)))) / 3.0:.1e}")   # the first difference alone
    1.5e-02
    """
    q = np.asarray(discharge, dtype=float)
    n = q.size
    if n < window or window < 3:
        raise ValueError(f"discharge: expected at least window = {window} (>= 3) samples, got {n}")
    half = window // 2
    trend = np.empty(n)
    for i in range(n):
        lo = min(max(i - half, 0), n - window)
        coef = np.polyfit(np.arange(lo, lo + window) - i, q[lo:lo + window], 2)
        trend[i] = coef[-1]
    return float(np.std(np.diff(q - trend)) / np.max(q))
