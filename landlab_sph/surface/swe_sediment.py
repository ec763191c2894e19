r"""Suspended sediment of the depth-averaged (2D manifold) SPH model.

Each water particle of :mod:`landlab_sph.surface.swe` (water volume :math:`V_i`
[m^3], vertical depth :math:`d_i` [m], footprint :math:`A_i = V_i / d_i`
[m^2]) carries a sediment (grain) volume :math:`S_i` [m^3]; its depth-averaged
volume concentration is :math:`C_i = S_i / V_i`. The laws are those of
:mod:`landlab_sph.engine.sediment` (written once for 2D and 3D); this module applies
them to columns of water:

* bed shear from the depth-averaged flow, Manning's law along the surface
  (the same friction that :func:`landlab_sph.surface.swe.apply_friction` applies):

  .. math:: \tau_i = \rho g n^2 |V_i|^2 / d_{n,i}^{1/3},

  with the surface speed :math:`|V|^2 = |v|^2 + (\nabla b\cdot v)^2` and the
  bed-normal depth :math:`d_n = d / J`; erosion
  :math:`J_e = K_e(\tau - \tau_c)^a` (:func:`landlab_sph.engine.sediment.erosion_rate`)
  over the footprint, :math:`E_i = J_e A_i` [m^3/s];
* deposition at :math:`v_s C_b` per unit bed area with the near-bed
  concentration :math:`C_b = \beta C` (Rouse-type near-bed factor
  :math:`\beta \ge 1`; :math:`\beta = 1` is a well-mixed column, the
  assumption of the settling-column solution
  :func:`landlab_sph.problems.sediment.settling_column_deposit`). In a column
  the settling drift is vertical, so the bed is the acceptor of the
  donor-acceptor drift of every particle: :math:`D_i = v_s \beta S_i / d_i`;
* exchange of each particle with its bed, the ODE
  :math:`dS_i/dt = E_i - k_i S_i`, :math:`k_i = \beta v_s / d_i`, integrated
  exactly over a step (:func:`exchange`), so S never goes negative; erosion is
  limited so that C never exceeds ``c_max`` (no clipping: the limited erosion
  is simply not taken from the bed). The equilibrium is
  :math:`C = J_e / (\beta v_s)`. The bed side of each particle's exchange
  goes to the node under it (``bed_exchange="node"``) or is shared among the
  nodes of its kernel footprint (``"footprint"``; :mod:`landlab_sph.surface.footprint`)
  and is multiplied by the step's morphological
  factor (fixed, or adaptive within a bed change per step of a fraction of
  the depth: :class:`SuspendedSediment`);
* horizontal diffusion of C in the column, :math:`\partial_t (dC) =
  \nabla\cdot(d D \nabla C)`, by the Cleary & Monaghan (1999) pair flux
  (:func:`landlab_sph.engine.sediment.diffusion_pair_flux` with the footprints as
  particle volumes and :math:`D d` as the diffusivities;
  :func:`diffusion_rates`). The flux is antisymmetric, so it conserves
  :math:`\sum S` to round-off; forward Euler within the step bound of
  :func:`diffusion_rates` keeps every new C a convex combination of old ones
  (a discrete maximum principle: 0 <= C <= c_max holds without clipping).

References
----------
Cleary, P. W. and Monaghan, J. J. (1999). Conduction modelling using smoothed
particle hydrodynamics. Journal of Computational Physics 148, 227-264.

Rychkov, I. (2009). SPH approaches to river modelling of varied complexity.
Aberystwyth University (the seed of this project).

Examples
--------
A column of 1 m with C = 0.01 settling at 1 cm/s for 10 s, no erosion: it
keeps exp(-0.1) of its sediment, the rest is deposited exactly:

>>> import numpy as np
>>> s, ero, dep = exchange(np.array([0.01]), np.array([1.0]), np.array([1.0]), np.array([0.0]), 0.01, 0.6, 10.0)
>>> bool(abs(s[0] - 0.01 * np.exp(-0.1)) < 1e-15), bool(abs(s[0] + dep[0] - 0.01) < 1e-17)
(True, True)
"""

import math
import warnings

import numpy as np

from landlab_sph.engine._numba import jit, pjit, prange
from landlab_sph.engine.nodes import nodes_at
from landlab_sph.surface.swe import per_particle
from landlab_sph.surface.footprint import footprint, kept_fraction, node_mean, share, share_limited
from landlab_sph.engine.kernels import kernel_f
from landlab_sph.engine.sediment import diffusion_pair_flux, erosion_rate, grain_settling_and_threshold

__all__ = [
    "WATER_DENSITY",
    "WATER_VISCOSITY",
    "SedimentParameters",
    "bed_shear_stress",
    "erosion_volume_rates",
    "exchange",
    "diffusion_rates",
]

WATER_DENSITY = 1000.0
"""Density of water rho [kg/m^3]."""

WATER_VISCOSITY = 1.0e-6
"""Kinematic viscosity of water nu [m^2/s] (20 C, rounded)."""


class SedimentParameters:
    """Sediment parameters of :class:`~landlab_sph.components.ShallowWaterSPH`,
    with the defaults that follow from the grain size.

    The values come checked (finite and within the ranges below) from the
    component, which checks all its keywords at the door
    (:mod:`landlab_sph.components._checks`).

    Parameters (the component's keywords, all required here; units in brackets)
    ----------
    erosion_coefficient : float or ndarray
        K_e [m/s/Pa^a], >= 0, one number or one value per node (each particle
        erodes at the value of the node under it); 0 everywhere switches
        erosion off.
    critical_shear_stress : float, ndarray or None
        tau_c [Pa], >= 0, one number or one value per node; default from
        ``grain_size`` by the Shields curve
        (:func:`landlab_sph.engine.sediment.critical_shear_stress`), else 0.
    erosion_exponent : float
        a [-], > 0.
    grain_size : float or None
        Grain diameter D [m], > 0.
    sediment_density : float
        rho_s [kg/m^3], > the water density.
    settling_velocity : float or None
        v_s [m/s], >= 0; default from ``grain_size`` by Ferguson & Church
        (2004) (:func:`landlab_sph.engine.sediment.settling_velocity`), else 0.
    sediment_diffusivity : float
        Horizontal diffusivity D [m^2/s], >= 0.
    porosity : float
        Bed porosity in [0, 1): bed change = grain volume / (1 - porosity).
    morphological_factor : float
        Multiplies the bed change of each step, >= 1 (1: none); with
        ``bed_change_fraction`` the largest factor of a step.
    bed_change_fraction : float or None
        None: every step uses ``morphological_factor``. A fraction f in
        (0, 1): each step uses the largest factor <= ``morphological_factor``
        (and >= 1) that keeps its bed change within f of the water depth at
        every node (an adaptive morphological factor).
    near_bed_factor : float
        beta = C_b / C >= 1, near-bed over depth-averaged concentration.
    bed_exchange : {"node", "footprint"}
        Where a particle's erosion and deposition act: all on the node under
        it, or shared over its kernel footprint (:mod:`landlab_sph.surface.footprint`).
    g : float
        Gravitational acceleration [m/s^2].

    The largest concentration is ``c_max = 1 - porosity`` (a suspension
    cannot be denser in grains than the bed it came from).
    """

    def __init__(
        self, *, erosion_coefficient, critical_shear_stress, erosion_exponent, grain_size, sediment_density,
        settling_velocity, sediment_diffusivity, porosity, morphological_factor, bed_change_fraction,
        near_bed_factor, bed_exchange, g,
    ):
        # no defaults here: the component's signature is the one place they live
        self.k_e = _number_or_nodes(erosion_coefficient)
        self.a = float(erosion_exponent)
        self.rho_s = float(sediment_density)
        self.grain_size = None if grain_size is None else float(grain_size)
        self.porosity = float(porosity)
        self.morphological_factor = float(morphological_factor)
        self.bed_change_fraction = None if bed_change_fraction is None else float(bed_change_fraction)
        self.beta = float(near_bed_factor)
        self.bed_exchange = bed_exchange
        self.diffusivity = float(sediment_diffusivity)
        mapped = critical_shear_stress is not None and np.ndim(critical_shear_stress) > 0
        self.v_s, self.tau_c = grain_settling_and_threshold(self.grain_size, self.rho_s, WATER_DENSITY,
                                                            WATER_VISCOSITY, g, settling_velocity,
                                                            None if mapped else critical_shear_stress)
        if mapped:  # one value per node
            self.tau_c = _number_or_nodes(critical_shear_stress)
        self.c_max = 1.0 - self.porosity

    @property
    def erodes(self):
        """True when K_e > 0 somewhere."""
        return bool(np.any(self.k_e > 0.0))


def _number_or_nodes(value):
    """A float, or a float array of one value per node."""
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


@jit
def bed_shear_stress(speed, depth_n, n_manning, rho, g):
    r"""Depth-averaged bed shear :math:`\tau = \rho g n^2 |V|^2 / d_n^{1/3}` [Pa].

    ``speed`` |V| [m/s] along the surface, ``depth_n`` bed-normal depth [m],
    ``n_manning`` [s/m^(1/3)]; the Manning stress whose friction
    :func:`landlab_sph.surface.swe.apply_friction` applies (:math:`\tau = \rho d_n c_f |V|`).
    """
    return rho * g * n_manning * n_manning * speed * speed / depth_n ** (1.0 / 3.0)


@pjit
def _erosion_rows_uniform(vx, vy, bx, by, depth, volume, n_manning, rho, g, tau_c, k_e, a):
    n = vx.shape[0]
    tau = np.empty(n)
    rate = np.empty(n)
    for i in prange(n):
        bv = bx[i] * vx[i] + by[i] * vy[i]
        speed = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i] + bv * bv)
        dn = depth[i] / math.sqrt(1.0 + bx[i] * bx[i] + by[i] * by[i])
        t = bed_shear_stress(speed, dn, n_manning, rho, g)
        tau[i] = t
        rate[i] = erosion_rate(t, tau_c, k_e, a) * volume[i] / depth[i]
    return tau, rate


@pjit
def _erosion_rows(vx, vy, bx, by, depth, volume, n_manning, n_stride, rho, g, tau_c, tau_stride, k_e, k_stride, a):
    n = vx.shape[0]
    tau = np.empty(n)
    rate = np.empty(n)
    for i in prange(n):
        bv = bx[i] * vx[i] + by[i] * vy[i]
        speed = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i] + bv * bv)
        dn = depth[i] / math.sqrt(1.0 + bx[i] * bx[i] + by[i] * by[i])
        t = bed_shear_stress(speed, dn, n_manning[i * n_stride], rho, g)
        tau[i] = t
        rate[i] = erosion_rate(t, tau_c[i * tau_stride], k_e[i * k_stride], a) * volume[i] / depth[i]
    return tau, rate


def erosion_volume_rates(vx, vy, bx, by, depth, volume, n_manning, rho, g, tau_c, k_e, a):
    r"""Bed shear [Pa] and eroded grain volume per time :math:`E_i = J_e(\tau_i) A_i` [m^3/s].

    Per particle: surface speed :math:`|V|^2 = |v|^2 + (\nabla b\cdot v)^2`,
    bed-normal depth :math:`d/J`, :func:`bed_shear_stress`, then
    :func:`landlab_sph.engine.sediment.erosion_rate` over the footprint
    :math:`A_i = V_i / d_i`. ``n_manning`` [s/m^(1/3)], ``tau_c`` [Pa] and
    ``k_e`` [m/s/Pa^a] are each one number or one value per particle (the
    component's values at the node under each particle).
    """
    if np.ndim(n_manning) == 0 and np.ndim(tau_c) == 0 and np.ndim(k_e) == 0:  # the loop of numbers, as it was
        return _erosion_rows_uniform(vx, vy, bx, by, depth, volume, float(n_manning), rho, g, float(tau_c),
                                     float(k_e), a)
    return _erosion_rows(vx, vy, bx, by, depth, volume, *per_particle(n_manning), rho, g, *per_particle(tau_c),
                         *per_particle(k_e), a)


@jit
def exchange(sediment, volume, depth, erosion, v_s_beta, c_max, dt):
    r"""Exact exchange of each particle with its bed over ``dt`` [s].

    Solves :math:`dS/dt = E - kS`, :math:`k = \beta v_s / d`, from
    :math:`S_0`: :math:`S = S_0 e^{-k\,dt} + (E/k)(1 - e^{-k\,dt})`, with the
    erosion E [m^3/s] reduced where it would take C = S/V above ``c_max``.

    Parameters
    ----------
    sediment, volume, depth, erosion : ndarray (n,)
        S_0 [m^3], water volume [m^3], depth [m], erosion demand E [m^3/s].
    v_s_beta : float
        beta v_s [m/s].
    c_max : float
        Largest concentration [-].
    dt : float
        Step [s].

    Returns
    -------
    sediment, eroded, deposited : ndarray (n,)
        New S [m^3] and the grain volumes taken from and given to the bed over
        the step [m^3]; ``S_0 + eroded - deposited`` is the new S.
    """
    n = sediment.shape[0]
    s_new = np.empty(n)
    eroded = np.empty(n)
    deposited = np.empty(n)
    for i in range(n):
        s0 = sediment[i]
        e = erosion[i]
        k = v_s_beta / depth[i]
        x = k * dt
        if x > 0.0:
            decay = math.exp(-x)
            grow = -math.expm1(-x)  # 1 - exp(-k dt), accurate for small k dt
            cap = c_max * volume[i]
            if e > 0.0 and s0 * decay + e * grow / k > cap:
                e = max((cap - s0 * decay) * k / grow, 0.0)
            s = s0 * decay + e * grow / k
        else:
            cap = c_max * volume[i]
            if e > 0.0 and s0 + e * dt > cap:
                e = max((cap - s0) / dt, 0.0)
            s = s0 + e * dt
        eroded[i] = e * dt
        deposited[i] = s0 + e * dt - s
        s_new[i] = s0 + eroded[i] - deposited[i]
    return s_new, eroded, deposited


@pjit
def diffusion_rates(first, count, nbr, row_of, x, y, h, area, conc, diffusivity_depth, kind):
    r"""Diffusion flux into each particle :math:`\sum_j \Phi^D_{ij}` [m^3/s] and its bound.

    Row k of the pair list ``first, count, nbr`` is particle k (store order);
    ``nbr`` indexes the sorted particles of the neighbour search, ``row_of``
    maps them to particles (-1 for mirror ghosts, which do not exchange: the
    wall is then a no-flux boundary and the sum stays antisymmetric). Each pair
    uses :func:`landlab_sph.engine.sediment.diffusion_pair_flux` with the footprints
    ``area`` [m^2] as volumes, ``diffusivity_depth`` = D d [m^3/s] and the mean
    :math:`F_{ij} = (F(r, h_i) + F(r, h_j))/2` (symmetric in i, j; the pair
    lists hold each pair in both rows). Returns ``(rate, bound)``; ``bound``
    [m^3/s] is :math:`\sum_j |c_{ij}|` for :math:`\Phi_{ij} = c_{ij}(C_i - C_j)`:
    an Euler step dt keeps C_i within its neighbours' range if
    dt * bound_i <= V_i.
    """
    m = first.shape[0]
    rate = np.zeros(m)
    bound = np.zeros(m)
    for k in prange(m):
        s = 0.0
        b = 0.0
        for p in range(first[k], first[k] + count[k]):
            j = row_of[nbr[p]]
            if j < 0 or j == k:
                continue
            dx = x[k] - x[j]
            dy = y[k] - y[j]
            r = math.sqrt(dx * dx + dy * dy)
            if r == 0.0:
                continue
            f = 0.5 * (kernel_f(kind, r, h[k], 2) + kernel_f(kind, r, h[j], 2))
            if f == 0.0:
                continue
            s += diffusion_pair_flux(f, area[k], area[j], conc[k], conc[j], diffusivity_depth[k], diffusivity_depth[j])
            b -= diffusion_pair_flux(f, area[k], area[j], 1.0, 0.0, diffusivity_depth[k], diffusivity_depth[j])
        rate[k] = s
        bound[k] = b
    return rate, bound


BED_STEP_SAFETY = 0.9
"""s_b: the bed's step aims at this fraction of ``bed_change_fraction`` (the
rate changes from step to step) [-]."""
BED_STEP_FLOOR = 0.25
"""c_b: the bed shortens a hydrodynamic step to no less than this fraction of
its CFL step [-]; a flow that erodes faster still gets a reduced factor."""


class SuspendedSediment:
    r"""State and step of the suspended sediment of one ShallowWaterSPH.

    Holds the budget (grain volumes [m^3] ``added`` with particles, ``eroded``
    from and ``deposited`` on the bed, ``removed`` at outlets: the
    hydrodynamic, unscaled volumes, which close to round-off; and ``bed``, the
    grain volume the bed gained, morphologically scaled) and the bed grain
    volume each node has given and received since the bed was last updated.
    Each particle's exchange goes to the open node under it, or is shared
    among the open nodes of its kernel footprint (``params.bed_exchange``;
    :mod:`landlab_sph.surface.footprint`). A step of length dt with
    exchange :math:`\Delta V` (deposited - eroded) at a node changes its bed by

    .. math:: \Delta z = M_s \Delta V / ((1 - \phi) A_{cell})

    and represents :math:`M_s\,dt` of bed evolution. :math:`M_s` is the
    morphological factor M, or, with ``params.bed_change_fraction`` f, the
    adaptive factor

    .. math:: M_s = \max\left(1, \min\left(M, \frac{f}{r_1}\right)\right), \qquad
              r_1 = \max_{\text{nodes}} \frac{|\Delta V|}{(1 - \phi) A_{cell}\, d},

    the largest factor that keeps the step's bed change within f of the
    water depth d (the kernel-weighted mean depth of the particles reaching
    the node) everywhere. The factor is the last resort: first the
    hydrodynamic step is shortened (:meth:`bed_time_step`) to

    .. math:: \Delta t_{bed} = \max\left(s_b \frac{f}{M \dot r_1},\; c_b\, \Delta t_{CFL}\right),
              \qquad \dot r_1 = r_1 / \Delta t \text{ of the previous step},

    (:data:`BED_STEP_SAFETY` s_b, :data:`BED_STEP_FLOOR` c_b), so that
    nearly every step keeps the full factor M: every hydrodynamic second then
    stands for M seconds of bed time, and the flow is sampled evenly in time.
    (Reducing the factor in the most erosive steps alone would give them
    less bed time than the calmer ones and bias the yield low, by about the
    fraction of steps reduced; ``benchmarks/README.md``, morphological
    acceleration.) ``record["short_steps"]`` counts the steps the bed
    shortened, ``record["limited_steps"]`` those whose factor was still
    reduced. With M = 1
    the bed's grain volume change plus the suspended and removed volumes is
    the added volume, to round-off; ``bed`` is the sum of :math:`M_s \Delta V`.

    Parameters
    ----------
    params : SedimentParameters
    shape : tuple of int
        Raster shape (rows, columns).
    x0, y0, dx, dy : float
        Position of node 0 and the spacings [m].
    open_node : ndarray of bool, optional
        The nodes whose bed may change (default all).
    """

    default_guard_fraction = 0.1
    """Largest bed change per hydrodynamic step with a fixed factor, as a fraction
    of the water depth [-]; above it the component warns that the morphological
    factor is too large."""

    def __init__(self, params, shape, x0, y0, dx, dy, open_node=None):
        self.params = params
        self._geometry = (x0, y0, dx, dy, shape[1], shape[0])
        self.cell_area = dx * dy
        n_nodes = shape[0] * shape[1]
        self.open_node = np.ones(n_nodes, dtype=bool) if open_node is None else np.asarray(open_node, dtype=bool)
        f = params.bed_change_fraction
        self.guard_fraction = self.default_guard_fraction if f is None else f
        self.node_eroded = np.zeros(n_nodes)
        self.node_deposited = np.zeros(n_nodes)
        self.budget = dict.fromkeys(("added", "eroded", "deposited", "removed", "bed"), 0.0)
        self.record = {"time": 0.0, "steps": 0, "limited_steps": 0, "short_steps": 0, "steps_over_guard": 0,
                       "largest_ratio": 0.0, "bed_rate": 0.0}
        self.worst_step_ratio = 0.0  # largest |dz per step| / depth seen since last reset
        self._depth_at_node = np.zeros(n_nodes)
        self._offer = (np.inf, np.inf)  # the last bed_time_step and its CFL step [s]

    def copy_state(self):
        """What :meth:`restore_state` needs to undo a failed step."""
        return (dict(self.budget), self.node_eroded.copy(), self.node_deposited.copy(), self.worst_step_ratio,
                dict(self.record))

    def restore_state(self, state):
        budget, ero, dep, worst, record = state
        self.budget = dict(budget)
        self.node_eroded[:] = ero
        self.node_deposited[:] = dep
        self.worst_step_ratio = worst
        self.record = dict(record)

    def bed_scale(self):
        """Bed thickness per bed grain volume at a node [1/m^2]: 1 / ((1 - phi) A_cell)."""
        return 1.0 / ((1.0 - self.params.porosity) * self.cell_area)

    def substep(self, st, pairs, slots, n_sorted, n_manning, g, kind, dt, soil=None):
        """Diffuse, erode and deposit over one hydrodynamic step ``dt`` [s].

        ``st`` is the particle store (fields x, y, vx, vy, bx, by, depth,
        volume, h, sediment), whose row k is row k of the pair list ``pairs``
        over the ``n_sorted`` sorted particles (real ones at ``slots``).
        ``soil`` (node array [m] or None) limits erosion to the soil present
        (at the largest factor, so a step with a smaller one erodes less than
        the soil could give). Each particle's exchange goes to its node or
        its footprint's open nodes.
        """
        p = self.params
        depth, volume = st["depth"], st["volume"]
        if p.diffusivity > 0.0 and len(st) > 1:
            self._diffuse(st, pairs, slots, n_sorted, kind, dt)
        fp = footprint(st["x"], st["y"], st["h"], self.open_node, *self._geometry, kind, p.bed_exchange == "node")
        n_nodes = self.node_eroded.size
        scale = None
        if p.erodes:
            k_e, tau_c = p.k_e, p.tau_c
            if np.ndim(k_e) or np.ndim(tau_c):  # the values of the node under each particle
                x0, y0, dx, dy, ncols, nrows = self._geometry
                node = nodes_at(st["x"], st["y"], x0, y0, dx, dy, nrows, ncols)
                k_e = k_e[node] if np.ndim(k_e) else k_e
                tau_c = tau_c[node] if np.ndim(tau_c) else tau_c
            _, rate = erosion_volume_rates(
                st["vx"], st["vy"], st["bx"], st["by"], depth, volume, n_manning, WATER_DENSITY, g, tau_c, k_e, p.a
            )
            if soil is not None:
                # unscaled grain volume each node can still give at the largest factor
                grains = soil * (1.0 - p.porosity) * self.cell_area + self.node_deposited - self.node_eroded
                avail = np.maximum(grains / p.morphological_factor, 0.0)
                demand = share(fp, rate * dt, n_nodes)
                scale = np.where(demand > avail, avail / np.where(demand > 0.0, demand, 1.0), 1.0)
                rate = rate * kept_fraction(fp, scale)
        else:
            rate = np.zeros(len(st))
        s, ero, dep = exchange(st["sediment"], volume, depth, rate, p.beta * p.v_s, p.c_max, dt)
        st["sediment"] = s
        ero_n = share(fp, ero, n_nodes) if scale is None else share_limited(fp, ero, scale, n_nodes)
        dep_n = share(fp, dep, n_nodes)
        self._depth_at_node = node_mean(fp, depth, n_nodes)
        offer, cfl_step = self._offer  # the bed set this step's length if its offer was the shortest
        short = offer < cfl_step and dt >= offer
        self._offer = (np.inf, np.inf)
        factor, ratio = self._step_factor(dep_n - ero_n)
        self.node_eroded += factor * ero_n
        self.node_deposited += factor * dep_n
        self.budget["eroded"] += float(ero_n.sum())
        self.budget["deposited"] += float(dep_n.sum())
        self.budget["bed"] += factor * float(dep_n.sum() - ero_n.sum())
        rec = self.record
        rec["time"] += factor * dt
        rec["steps"] += 1
        rec["limited_steps"] += int(factor < p.morphological_factor)
        rec["short_steps"] += int(short)
        rec["bed_rate"] = ratio / (factor * dt)  # r_1 per second at factor 1 [1/s]
        rec["steps_over_guard"] += int(ratio > self.guard_fraction)
        rec["largest_ratio"] = max(rec["largest_ratio"], ratio)
        self.worst_step_ratio = max(self.worst_step_ratio, ratio)

    def settle(self, x, y, grains):
        """Grains [m^3] that settle at once on the bed at the nodes under (x, y) [m]
        (factor 1; the points are over open nodes)."""
        x0, y0, dx, dy, ncols, nrows = self._geometry
        node = nodes_at(x, y, x0, y0, dx, dy, nrows, ncols)
        dep = np.bincount(node, weights=grains, minlength=self.node_deposited.size)
        self.node_deposited += dep
        total = float(dep.sum())
        self.budget["deposited"] += total
        self.budget["bed"] += total

    def bed_time_step(self, cfl_step=0.0):
        """The longest hydrodynamic step [s] that keeps the next step's bed
        change within ``bed_change_fraction`` at the full factor, from the last
        step's rate, but not below :data:`BED_STEP_FLOOR` x ``cfl_step`` [s]
        (inf without a fraction or before any bed change)."""
        f, rate = self.params.bed_change_fraction, self.record["bed_rate"]
        offer = np.inf
        if f is not None and rate > 0.0:
            offer = max(BED_STEP_SAFETY * f / (self.params.morphological_factor * rate), BED_STEP_FLOOR * cfl_step)
        self._offer = (offer, cfl_step)
        return offer

    def idle(self, dt):
        """``dt`` [s] without water: bed time passes at the full factor."""
        self.record["time"] += self.params.morphological_factor * dt

    def _step_factor(self, net):
        """The morphological factor of a step with net exchange ``net`` [m^3] per
        node, and the largest bed change / depth it gives [-]."""
        p = self.params
        changed = net != 0.0
        if not changed.any():
            return p.morphological_factor, 0.0
        depth = np.maximum(self._depth_at_node[changed], 1e-300)
        per_factor = float(np.max(np.abs(net[changed]) / depth)) * self.bed_scale()
        factor = p.morphological_factor
        f = p.bed_change_fraction
        if f is not None and factor * per_factor > f:
            if per_factor < f:
                return f / per_factor, f  # exactly f (the product could round above it)
            factor = 1.0
        return factor, factor * per_factor

    def _diffuse(self, st, pairs, slots, n_sorted, kind, dt):
        """Forward Euler of :func:`diffusion_rates`, sub-cycled within its bound."""
        first, count, nbr = pairs
        row_of = np.full(n_sorted, -1, dtype=np.int64)
        row_of[slots] = np.arange(slots.size)
        depth, volume = st["depth"], st["volume"]
        area = volume / depth
        dd = self.params.diffusivity * depth
        x, y, h = st["x"], st["y"], st["h"]
        s = st["sediment"].copy()
        remaining = dt
        while remaining > 0.0:
            rate, bound = diffusion_rates(first, count, nbr, row_of, x, y, h, area, s / volume, dd, kind)
            limit = 0.5 * float(np.min(volume / np.maximum(bound, 1e-300)))
            sub = min(remaining, limit)
            s = s + sub * rate
            remaining = remaining - sub if sub < remaining else 0.0
        st["sediment"] = s

    def take_bed_change(self):
        """Bed elevation change of every node [m] since the last call, and the
        bed grain volumes eroded and deposited there [m^3]; resets them."""
        eroded, deposited = self.node_eroded.copy(), self.node_deposited.copy()
        dz = (deposited - eroded) * self.bed_scale()
        self.node_eroded[:] = 0.0
        self.node_deposited[:] = 0.0
        return dz, eroded, deposited

    def warn_if_fast_bed(self):
        """Warn (once per call) if a step since the last call moved the bed by
        more than :attr:`guard_fraction` of the water depth; resets the record."""
        ratio, self.worst_step_ratio = self.worst_step_ratio, 0.0
        if ratio > self.guard_fraction:
            remedy = (
                "reduce morphological_factor" if self.params.bed_change_fraction is None
                else "even at factor 1 (the flow itself erodes that fast)"
            )
            warnings.warn(
                f"morphological_factor: the bed moved by {ratio:.3g} times the water depth in one "
                f"hydrodynamic step (more than {self.guard_fraction}); {remedy}",
                RuntimeWarning,
                stacklevel=3,
            )

    def pending_ratio(self):
        """Largest |pending bed change| / depth at the nodes with water at the
        last :meth:`substep` [-]."""
        net = self.node_deposited - self.node_eroded
        wet = (net != 0.0) & (self._depth_at_node > 0.0)
        if not wet.any():
            return 0.0
        return float(np.max(np.abs(net[wet]) / self._depth_at_node[wet])) * self.bed_scale()
