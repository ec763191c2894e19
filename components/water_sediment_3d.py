r"""WaterSedimentSPH3D: 3D SPH of water and dissolved sediment over the grid's bed.

The seed's level-2 model (Rychkov 2009): weakly compressible SPH in which every
particle is water carrying a sediment volume fraction :math:`C`, over a bed
built from ``topographic__elevation``, exchanging erosion and deposition with
it. The physics lives in the engine (:mod:`landlab_sph.wcsph.wcsph3d`,
:mod:`landlab_sph.wcsph.wcsph3d_boundary`, :mod:`landlab_sph.engine.sediment`); this module
holds the state and drives the passes.
"""

import copy
import math
import warnings

import numpy as np
from landlab import Component, RasterModelGrid

from landlab_sph.components._budgets import sediment_budget, water_budget
from landlab_sph.components._checkpoint import Checkpointed
from landlab_sph.components import _checks as checks
from landlab_sph.components._docs import (
    ADD_PARTICLES, SEDIMENT_BUDGET, WATER_BUDGET, documented,
)
from landlab_sph.components._fields import (grid_kept_on_failure, info, particle_dataset, step_kept_on_failure,
                                            write_water)
from landlab_sph.components._runoff import GridRunoff, stack_volume
from landlab_sph.components._sediment_3d import BedExchange3D, sediment_keywords
from landlab_sph.engine.particles import ParticleStore
from landlab_sph.errors import SPHStepError
from landlab_sph.wcsph.wcsph3d import (
    boundary_state,
    fluid_rates,
    kick,
    predict,
    tait_coefficient,
    tait_pressure,
    time_step,
)
from landlab_sph.engine.nodes import OPEN, WALL, classify_nodes
from landlab_sph.engine.kernels import SUPPORT
from landlab_sph.wcsph.bed import Bed
from landlab_sph.wcsph.pair_tables import PairTables
from landlab_sph.wcsph.seeding import default_sound_speed, fill_to_surface, hydrostatic_density

__all__ = ["WaterSedimentSPH3D"]

class WaterSedimentSPH3D(Checkpointed, Component):
    r"""3D weakly compressible SPH of water carrying dissolved sediment over a raster bed.

    Every particle is water of reference volume :math:`s^3` (``s`` the particle
    spacing) carrying a sediment volume :math:`S = s^3 C`. Each step (one
    kick-drift-kick leapfrog step, :mod:`landlab_sph.wcsph.wcsph3d`):

    .. math:: \frac{d\rho_i}{dt} = \sum_j m_j \mathbf{v}_{ij}\cdot\nabla_i W_{ij}
              + \delta\text{-SPH}, \quad
              \frac{d\mathbf{v}_i}{dt} = -\sum_j m_j\Big(\frac{p_i}{\rho_i^2}
              + \frac{p_j}{\rho_j^2} + \Pi_{ij}\Big)\nabla_i W_{ij} + \mathbf{g},
              \quad p = \frac{c_0^2\rho_0}{7}\Big(\big(\tfrac{\rho}{\rho_0}\big)^7 - 1\Big)

    with the Wendland C2 kernel (support 2h), Monaghan's artificial viscosity,
    delta-SPH density diffusion with Fourtakas' hydrostatic correction, and
    boundary particles laid in layers under the bed and in the walls, with
    pressure extrapolated from the fluid (Adami et al. 2012). Sediment
    (:mod:`landlab_sph.engine.sediment`): settling drift :math:`v_s` by the
    donor-acceptor flux, SPH diffusion of C, deposition into the bed's boundary
    particles by the same flux, and erosion
    :math:`J_e = K_e(\tau - \tau_c)^a`, :math:`\tau = K (v_{rel}/h)^n` from the
    particles within one spacing of the bed. The bed changes by
    :math:`\Delta z = (V_{dep} - V_{ero}) / ((1 - \phi) A)` at the node under the
    particle, applied at the end of every :meth:`run_one_step`, after which the
    boundary particles are laid again on the new bed.

    Grid: CLOSED nodes are vertical walls (their cell, at every height);
    FIXED_VALUE and FIXED_GRADIENT nodes are open outlets (a particle entering
    their cell leaves, and is counted); core nodes are open bed. The elevation
    of CLOSED nodes is not used. Boundaries are read when the component is
    created (LOOPED ones and a grid with every node CLOSED are refused); a
    later change of ``status_at_node`` is an error at the next
    :meth:`run_one_step` (the bed, in contrast, may change between calls).
    Water comes from :meth:`add_particles`, an
    initial ``surface_water__depth`` (filled with particles at construction; a
    wet node thinner than one particle layer gets none, with a warning) and
    ``water__unit_flux_in`` (node stores of a
    :class:`landlab_sph.engine.runoff.RunoffSource`, as in ShallowWaterSPH:
    particles are born at the water surface of a node whenever its store
    reaches ``runoff_particle_volume``, at the start of :meth:`run_one_step`;
    runoff on outlet nodes leaves at once). Output fields are column integrals over each node's
    cell: depth = water volume / cell area, velocity = the speed of the
    volume-averaged horizontal velocity, discharge = depth x velocity x the mean
    cell width. Water volumes are at the reference density (mass / rho0).

    Parameters
    ----------
    grid : RasterModelGrid
        The grid, with ``topographic__elevation`` [m].
    particle_spacing : float, optional
        Particle spacing s [m], > 0 (default: a quarter of the smaller node
        spacing). ``dx / s`` an integer puts walls exactly on cell faces.
    smoothing_factor : float, optional
        h / s [-], in [1, 2] (default 1.5).
    density : float, optional
        Water reference density rho0 [kg/m^3], in (0, 5000] (default 1000).
    gravity : float, optional
        Gravitational acceleration g [m/s^2], >= 0 (default 9.81).
    sound_speed : float, optional
        Numerical sound speed c0 [m/s], > 0. Default: ``10 (u_max + 2 sqrt(g
        dZ))`` from the first particles, with u_max their largest speed and dZ
        their height above the lowest open bed
        (:func:`landlab_sph.wcsph.seeding.default_sound_speed`).
    artificial_viscosity : float, optional
        Monaghan's alpha [-], in [0, 1] (default 0.02).
    wall_viscosity : float, optional
        Monaghan's alpha [-] between fluid and boundary particles, in [0, 1]
        (default 0: free-slip bed and walls).
    density_diffusion : float, optional
        delta-SPH coefficient delta [-], in [0, 1] (default 0.1).
    cfl : float, optional
        Courant number of the sub-steps [-], in (0, 0.5] (default 0.2).
    grain_size : float, optional
        Sediment grain diameter D [m], > 0 (default 2e-4).
    sediment_density : float, optional
        Grain density rho_s [kg/m^3], > density (default 2650).
    kinematic_viscosity : float, optional
        nu [m^2/s], > 0 (default 1e-6); used by the settling and Shields laws.
    settling_velocity : float, optional
        v_s [m/s], >= 0. Default: Ferguson & Church (2004) for ``grain_size``.
    sediment_diffusivity : float, optional
        Diffusivity of C [m^2/s], >= 0 (default 0).
    erosion_coefficient : float, optional
        K_e [m/s/Pa^a], >= 0 (default 0: no erosion).
    critical_shear_stress : float, optional
        tau_c [Pa], >= 0. Default: Shields curve for ``grain_size``.
    erosion_exponent : float, optional
        a [-], > 0 (default 1).
    shear_constant : float, optional
        K of tau = K theta^n [Pa s^n], >= 0 (default 1e-3, water's viscosity).
    shear_exponent : float, optional
        n [-], > 0 (default 1).
    porosity : float, optional
        Bed porosity phi [-], in [0, 1) (default 0.4).
    neighbour_skin : float, optional
        Skin of the pair tables [-], in [0, 1], as a fraction of the kernel
        support 2h (default 0.1): the tables list the pairs within
        (1 + skin) 2h and are rebuilt when a particle has moved half the skin
        since their build (0: every sub-step). Results depend on it only through
        the order of the pair sums (round-off). The tables hold 4 bytes per
        listed pair.
    channel_area_threshold : float or None, optional
        Drainage area [m^2] from which a node is a channel node: runoff on
        hillslope nodes is routed down the flow receivers to the first channel
        node and born there (channel mode, as in ShallowWaterSPH); None
        (default): born where it falls.
    runoff_particle_volume : float, optional
        Water of each runoff birth [m^3], a whole number k of particle volumes
        s^3 (default s^3): a birth is k particles stacked over its node.
    seed : int, optional
        Seed of the jitter of runoff-born particles (default 0).

    Examples
    --------
    A still tank 0.3 m x 0.3 m, 0.15 m deep, filled from ``surface_water__depth``;
    after 0.2 s the pressure at the bottom is the weight of the water above it:

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_sph.components import WaterSedimentSPH3D
    >>> grid = RasterModelGrid((5, 5), xy_spacing=0.1)
    >>> grid.set_closed_boundaries_at_grid_edges(True, True, True, True)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> depth = grid.add_zeros("surface_water__depth", at="node")
    >>> depth[grid.core_nodes] = 0.15
    >>> sph = WaterSedimentSPH3D(grid, particle_spacing=0.025)
    >>> sph.number_of_particles  # 0.3 x 0.3 x 0.15 m^3 / 0.025^3 m^3
    864
    >>> sph.run_one_step(0.2)
    >>> p = sph.particles
    >>> bottom = (p.z < 0.025) & (abs(p.x - 0.2) < 0.075) & (abs(p.y - 0.2) < 0.075)
    >>> p_bed = (p.pressure + p.density * 9.81 * p.z)[bottom].mean()
    >>> bool(abs(p_bed / (1000.0 * 9.81 * 0.15) - 1.0) < 0.02)
    True
    >>> abs(sph.water_budget["residual"]) < 1e-15
    True
    >>> round(float(grid.at_node["surface_water__depth"][grid.core_nodes].mean()), 6)
    0.15

    References
    ----------
    Rychkov, I. (2009). SPH approaches to river modelling of varied complexity.
    Adami, S., Hu, X. Y. and Adams, N. A. (2012). J. Comput. Phys. 231, 7057-7075.
    Monaghan, J. J. (1992). Annu. Rev. Astron. Astrophys. 30, 543-574.
    """

    _name = "WaterSedimentSPH3D"

    _unit_agnostic = False

    _cite_as = """
    @misc{landlab_sph,
      title = {landlab_sph: Smoothed Particle Hydrodynamics of water and sediment
               as Landlab components},
      note = {WaterSedimentSPH3D, after I. Rychkov (2009), SPH approaches to river
              modelling of varied complexity, Aberystwyth University}
    }
    """

    _info = info(
        topographic__elevation=("inout", False),
        water__unit_flux_in=("in", True),
        soil__depth=("inout", True),
        surface_water__depth=("out", False),
        surface_water__velocity=("out", False),
        surface_water__discharge=("out", False),
        sediment__erosion_flux=("out", False),
        sediment__deposition_flux=("out", False),
    )

    max_density_variation = 0.1
    """A step whose |rho / rho0 - 1| exceeds this fails (the flow is not weakly compressible)."""

    def __init__(
        self,
        grid,
        *,
        particle_spacing=None,
        smoothing_factor=1.5,
        density=1000.0,
        gravity=9.81,
        sound_speed=None,
        artificial_viscosity=0.02,
        wall_viscosity=0.0,
        density_diffusion=0.1,
        cfl=0.2,
        grain_size=2.0e-4,
        sediment_density=2650.0,
        kinematic_viscosity=1.0e-6,
        settling_velocity=None,
        sediment_diffusivity=0.0,
        erosion_coefficient=0.0,
        critical_shear_stress=None,
        erosion_exponent=1.0,
        shear_constant=1.0e-3,
        shear_exponent=1.0,
        porosity=0.4,
        neighbour_skin=0.1,
        channel_area_threshold=None,
        runoff_particle_volume=None,
        seed=0,
    ):
        self._parameters = {k: v for k, v in locals().items() if k not in ("self", "grid", "__class__")}
        if not isinstance(grid, RasterModelGrid):
            raise TypeError(f"grid: WaterSedimentSPH3D needs a RasterModelGrid, got {type(grid).__name__}")
        # every check before anything is added to the grid
        if "topographic__elevation" not in grid.at_node:
            raise ValueError("topographic__elevation: required field missing at nodes")
        checks.node_field(grid, "topographic__elevation")
        checks.node_field(grid, "soil__depth", lo=0.0)
        initial_depth = checks.node_field(grid, "surface_water__depth", lo=0.0)
        number = checks.number
        dx, dy = float(grid.dx), float(grid.dy)
        if particle_spacing is None:
            particle_spacing = 0.25 * min(dx, dy)
        self._s = number("particle_spacing", particle_spacing, lo=0.0, lo_open=True, units="m")
        self._h = number("smoothing_factor", smoothing_factor, lo=1.0, hi=2.0) * self._s
        self._rho0 = number("density", density, lo=0.0, hi=5000.0, lo_open=True, units="kg/m**3")
        self._g = number("gravity", gravity, lo=0.0, units="m/s**2")
        self._c0 = number("sound_speed", sound_speed, lo=0.0, lo_open=True, units="m/s", allow_none=True)
        self._b = None if self._c0 is None else tait_coefficient(self._c0, self._rho0)
        self._alpha = number("artificial_viscosity", artificial_viscosity, lo=0.0, hi=1.0)
        self._alpha_b = number("wall_viscosity", wall_viscosity, lo=0.0, hi=1.0)
        self._delta = number("density_diffusion", density_diffusion, lo=0.0, hi=1.0)
        self._cfl = number("cfl", cfl, lo=0.0, hi=0.5, lo_open=True)
        sediment = sediment_keywords(
            density=self._rho0, gravity=self._g, grain_size=grain_size, sediment_density=sediment_density,
            kinematic_viscosity=kinematic_viscosity, settling_velocity=settling_velocity,
            sediment_diffusivity=sediment_diffusivity, erosion_coefficient=erosion_coefficient,
            critical_shear_stress=critical_shear_stress, erosion_exponent=erosion_exponent,
            shear_constant=shear_constant, shear_exponent=shear_exponent, porosity=porosity,
        )
        self._skin = number("neighbour_skin", neighbour_skin, lo=0.0, hi=1.0)
        threshold = number("channel_area_threshold", channel_area_threshold, lo=0.0, lo_open=True, units="m**2",
                           allow_none=True)
        self._vref = self._s**3
        runoff_volume = stack_volume(runoff_particle_volume, self._vref)
        seed = checks.integer("seed", seed, lo=0, allow_none=True)
        self._status = classify_nodes(grid.status_at_node, grid.shape)
        self._status_read = np.array(grid.status_at_node)  # boundaries are fixed at construction
        super().__init__(grid)

        with grid_kept_on_failure(grid):
            self._dx, self._dy = dx, dy
            self._cell_area = dx * dy
            self._mass = self._rho0 * self._vref

            vector = (np.float64, (3,))  # position [m], velocity [m/s], acceleration [m/s^2]
            self._store = ParticleStore({"pos": vector, "vel": vector, "acc": vector, "rho": np.float64,
                                         "drho": np.float64, "sed": np.float64})  # [kg/m^3], [kg/m^3/s], [m^3]
            self._runoff = GridRunoff(grid, self._status, threshold, runoff_volume, seed)
            self._time = 0.0
            self._water = dict.fromkeys(("added", "outflow"), 0.0)
            self._hydrograph = ([], [])  # end time [s] and mean outflow [m^3/s] of each run_one_step
            self._bed_exchange = BedExchange3D(grid, h=self._h, s=self._s, **sediment)
            self.guard_count = 0
            """Number of times the geometric guard had to hold a particle out of the bed or a wall."""
            self.escaped_count = 0
            """Number of particles that left the grid other than through an outlet cell."""
            self._rates_valid = False
            self._pairs = PairTables(self._h, self._skin)
            self._bed = Bed(self._status, float(grid.x_of_node[0]), float(grid.y_of_node[0]), dx, dy, self._s,
                            int(math.ceil(SUPPORT * self._h / self._s - 1e-9)), 4.0 * self._h,
                            self._pairs.boundary_cells)
            self._lay_bed()

            self.initialize_output_fields()  # an existing surface_water__depth (the initial depth) stays
            if initial_depth is not None and not getattr(self, "_restoring", False):
                self._seed_from_depth(initial_depth)
            self._write_water_fields()

    # ------------------------------------------------------------------ inputs
    def _ensure_sound_speed(self, z_max, u_max):
        """The default sound speed (:func:`landlab_sph.wcsph.seeding.default_sound_speed`) for the first
        water, reaching ``z_max`` [m] at speeds up to ``u_max`` [m/s], if none is set yet."""
        if self._c0 is None:
            z = self._grid.at_node["topographic__elevation"].reshape(self._status.shape)
            self._c0 = default_sound_speed(z_max - float(z[self._status != WALL].min()), u_max, self._g, self._s)
        self._set_sound_speed(self._c0)

    def _set_sound_speed(self, c0):
        """c0 [m/s] (None: not yet known) and the Tait coefficient B = c0^2 rho0 / 7 [Pa]."""
        self._c0 = None if c0 is None else float(c0)
        self._b = None if c0 is None else tait_coefficient(self._c0, self._rho0)

    @documented(
        ADD_PARTICLES, what=" of volume s^3 at (x, y, z) [m]",
        positions="x, y, z : array_like\n    Positions [m]; each over a core (open) cell and above the bed.",
        velocity="u, v, w", switch="", bad="", below=" or at or below the bed",
        notes="\nThe initial density is hydrostatic for the new water above each\nparticle in its column of width s.\n",
    )
    def add_particles(self, x, y, z, u=None, v=None, w=None, concentration=None):
        p = checks.check_particles(
            self._status, self._bed.geometry, x=x, y=y, z=z, bed=self._bed.elevation,
            concentration=concentration, c_max=1.0 - self._bed_exchange.porosity, u=u, v=v, w=w,
        )
        n = p["x"].size
        if n == 0:
            return np.zeros(0, dtype=np.int64)
        xyz = np.column_stack([p["x"], p["y"], p["z"]])
        c = p["concentration"]
        vel = np.column_stack([p["u"], p["v"], p["w"]])
        self._ensure_sound_speed(float(xyz[:, 2].max()), float(np.sqrt((vel**2).sum(axis=1)).max()))
        rho = hydrostatic_density(xyz, self._s, self._rho0, self._g, self._b)
        ids = self._store.add(pos=xyz, vel=vel, acc=0.0, rho=rho, drho=0.0, sed=c * self._vref)
        self._water["added"] += n * self._vref
        self._bed_exchange.budget["added"] += float((c * self._vref).sum())
        self._rates_valid = False
        self._pairs.drop()
        if float(xyz[:, 2].max()) > self._bed.top - 2.0 * self._h:
            self._lay_bed()
        return ids

    def _seed_from_depth(self, depth):
        """Fill the wet open cells of ``depth`` [m] (checked) with particles on the lattice of
        spacing s up to the water surface z + depth (:func:`landlab_sph.wcsph.seeding.fill_to_surface`).
        A wet node too thin for one layer gets none, with a ``UserWarning``."""
        wet = (depth.reshape(self._status.shape) > 0.0) & (self._status == OPEN)
        if not wet.any():
            return
        z = self._grid.at_node["topographic__elevation"].reshape(self._status.shape)
        pts, unseeded = fill_to_surface(z + depth.reshape(z.shape), wet, self._bed.filled, *self._bed.geometry,
                                        self._s)
        if unseeded:
            thin = depth[unseeded]
            warnings.warn(
                f"surface_water__depth: {len(unseeded)} wet node(s) (e.g. node {unseeded[0]}; depths "
                f"{float(thin.min()):.4g} to {float(thin.max()):.4g} m) are thinner than one particle layer at "
                f"particle_spacing = {self._s:g} m and get no particles ({float(thin.sum()) * self._cell_area:.4g} "
                f"m^3 of water dropped); seeding them needs a particle_spacing of at most about "
                f"{float(thin.min()):.4g} m",
                UserWarning, stacklevel=3,
            )
        if pts.shape[0]:
            self.add_particles(pts[:, 0], pts[:, 1], pts[:, 2])

    # ------------------------------------------------------------------- bed
    def _lay_bed(self, z=None, z_top=None):
        """Lay the boundary particles on the bed ``z`` [m at nodes] (default the grid's), and walls up
        to ``z_top`` [m] (default 4 h above the bed and the water); particles below the new bed are lifted."""
        z = checks.node_values("topographic__elevation", self._grid.at_node["topographic__elevation"] if z is None
                               else z, self._grid.number_of_nodes)
        water_top = float(self._store["pos"][:, 2].max()) if len(self._store) else -np.inf
        self._bed.lay(z, z_top, water_top)
        if len(self._store):
            self.guard_count += self._bed.lift(self._store["pos"])
        self._rates_valid = False
        self._pairs.drop()

    # ------------------------------------------------------------------ steps
    def _evaluate(self, dt_pred):
        """Boundary pressure and fluid rates, predicted dt_pred ahead (pair tables rebuilt if stale)."""
        st = self._store
        if self._pairs.stale(st["pos"]):
            self._pairs.build(st, self._bed.positions, self._bed.cells)
        fluid_pairs, boundary_pairs, boundary_fluid, active = self._pairs.tables
        vel, p = predict(st["vel"], st["acc"], st["rho"], st["drho"], dt_pred, self._rho0, self._b)
        rho = st["rho"] + dt_pred * st["drho"]
        bed = self._bed
        bp, brho = boundary_state(bed.positions, st["pos"], rho, p, self._h, -self._g, self._rho0, self._b,
                                  boundary_fluid, active)
        acc, drho = fluid_rates(
            st["pos"], vel, rho, p, np.full(len(st), self._mass), bed.positions, brho, bp, self._vref,
            self._h, self._c0, self._rho0, self._alpha, self._alpha_b, self._delta, -self._g, fluid_pairs, boundary_pairs,
            active,
        )
        st["acc"] = acc
        st["drho"] = drho
        self._rates_valid = True

    def _substep(self, dt):
        st = self._store
        kick(st["vel"], st["acc"], st["rho"], st["drho"], 0.5 * dt)
        flag = self._bed.drift(st["pos"], st["vel"], dt)
        self.guard_count += int((flag == 1).sum())
        leave = flag >= 2
        if leave.any():
            self.escaped_count += int((flag == 3).sum())
            self._water["outflow"] += int(leave.sum()) * self._vref
            self._bed_exchange.budget["outflow"] += float(st["sed"][leave].sum())
            st.remove(leave)
            self._pairs.drop()
        if len(st) == 0:
            return
        self._evaluate(0.5 * dt)
        kick(st["vel"], st["acc"], st["rho"], st["drho"], 0.5 * dt)
        if self._bed_exchange.active(st):
            fluid_pairs, boundary_pairs, _, _ = self._pairs.tables
            bed = self._bed
            self._bed_exchange.substep(st, self._mass / st["rho"], (fluid_pairs, boundary_pairs),
                                       (bed.positions, bed.volumes, bed.accepts), bed.filled, bed.geometry, dt)
        rho = st["rho"]
        dev = np.abs(rho / self._rho0 - 1.0)
        if not (np.all(np.isfinite(st["pos"])) and np.all(np.isfinite(st["vel"])) and dev.max() <= self.max_density_variation):
            raise SPHStepError(
                f"step failed at t + {self._elapsed:.6g} s: max |rho/rho0 - 1| = {np.nanmax(dev):.3g} "
                f"(limit {self.max_density_variation}) or non-finite state; the flow is not weakly "
                f"compressible at sound_speed = {self._c0:.4g} m/s (raise it or reduce dt)"
            )

    def run_one_step(self, dt):
        """Advance the model by ``dt`` [s], sub-stepping at its own stable step.

        Raises
        ------
        ValueError
            If dt is not a finite number > 0, ``status_at_node`` changed since
            construction, or the elevation, soil depth or runoff rate has
            non-finite (or negative) values; nothing is changed.
        landlab_sph.SPHStepError
            If anything fails within the step (the flow left the weakly
            compressible range, or an error of the engine, its
            ``__cause__``); particles, budgets, clock, hydrograph and grid
            fields are then as they were before the call.
        """
        dt = checks.number("dt", dt, lo=0.0, lo_open=True, units="s")
        checks.unchanged_status("WaterSedimentSPH3D", self._grid.status_at_node, self._status_read)
        checks.node_field(self._grid, "topographic__elevation")
        checks.node_field(self._grid, "soil__depth", lo=0.0)
        checks.node_field(self._grid, "water__unit_flux_in", lo=0.0, units="m/s")
        with step_kept_on_failure(self, self._kept()):
            out_before = self.water_budget["removed"]
            self._advance(dt)
            self._time += dt
            self._hydrograph[0].append(self._time)
            self._hydrograph[1].append((self.water_budget["removed"] - out_before) / dt)

    def _kept(self):
        """A function that puts the state of now back (the pair tables are rebuilt instead; their count is kept)."""
        shared = {id(self._grid): self._grid, id(self._pairs): self._pairs}  # the runoff's grid, the bed's tables
        saved = copy.deepcopy({k: v for k, v in self.__dict__.items() if k not in ("_grid", "_pairs")}, shared)
        builds = self._pairs.builds

        def restore():
            self.__dict__.update(saved)
            self._pairs.drop()
            self._pairs.builds = builds

        return restore

    def _advance(self, dt):
        if not np.array_equal(self._grid.at_node["topographic__elevation"], self._bed.z):
            self._lay_bed()
        self._runoff.follow_bed()
        self._births(dt)
        self._bed_exchange.start_step()
        self._elapsed = 0.0
        st = self._store
        while self._elapsed < dt and len(st):
            if not self._rates_valid:
                self._evaluate(0.0)
            step = time_step(self._h, self._c0, st["vel"], st["acc"], self._cfl)
            step = min(step, self._bed_exchange.stable_step())
            remaining = dt - self._elapsed
            if step >= remaining * (1.0 - 1e-12):
                step = remaining
            self._substep(step)
            self._elapsed = dt if step == remaining else self._elapsed + step
            if len(st) and float(st["pos"][:, 2].max()) > self._bed.top - 2.0 * self._h:
                self._lay_bed()
        if self._bed_exchange.finish(dt):
            self._lay_bed()
        self._write_water_fields()

    def _births(self, dt):
        """Runoff of ``dt`` [s] into the node stores and its births at rest and at rho0
        (:meth:`components._runoff.GridRunoff.stacked_births`)."""
        xyz = self._runoff.stacked_births(dt, self._s, self._bed.elevation, self._water_top)
        if xyz.shape[0] == 0:
            return
        self._ensure_sound_speed(float(xyz[:, 2].max()), 0.0)
        self._store.add(pos=xyz, vel=0.0, acc=np.array([0.0, 0.0, -self._g]), rho=self._rho0, drho=0.0, sed=0.0)
        self._pairs.drop()
        if float(xyz[:, 2].max()) > self._bed.top - 2.0 * self._h:
            self._lay_bed()

    def _water_top(self):
        """Elevation [m] of the highest particle over each node (-inf where there is none)."""
        top = np.full(self._grid.number_of_nodes, -np.inf)
        if len(self._store):
            np.maximum.at(top, self._bed.node_of(self._store["pos"], self._store["vel"]), self._store["pos"][:, 2])
        return top

    def _write_water_fields(self):
        volume, speed = self._bed.columns(self._store["pos"], self._store["vel"], self._vref)
        write_water(self._grid, volume / self._cell_area, speed, 0.5 * (self._dx + self._dy))

    # ---------------------------------------------------------------- outputs
    @property
    def time(self):
        """Simulated time [s]: the sum of the ``dt`` of every :meth:`run_one_step`."""
        return self._time

    @property
    def outlet_hydrograph(self):
        """Outflow of each :meth:`run_one_step`: ``time`` (end of the step) [s] and
        ``discharge`` (water volume that left through the outlets during the step,
        divided by its ``dt``) [m^3/s], as arrays."""
        return {"time": np.array(self._hydrograph[0]), "discharge": np.array(self._hydrograph[1])}

    @property
    def table_builds(self):
        """Number of times the pair tables were built (:class:`~landlab_sph.wcsph.pair_tables.PairTables`)."""
        return self._pairs.builds

    @property
    def number_of_particles(self):
        """Number of fluid particles."""
        return len(self._store)

    @property
    def runoff(self):
        """The :class:`~landlab_sph.engine.runoff.RunoffSource` of the births (node stores)."""
        return self._runoff.source

    @property
    def sound_speed(self):
        """Numerical sound speed c0 [m/s] (None until the first particles exist)."""
        return self._c0

    @property
    def smoothing_length(self):
        """Smoothing length h [m]."""
        return self._h

    @property
    def particle_spacing(self):
        """Particle spacing s [m]."""
        return self._s

    @property
    def settling_velocity(self):
        """Settling velocity v_s [m/s] of the sediment."""
        return self._bed_exchange.vs

    @property
    def critical_shear_stress(self):
        """Critical shear stress tau_c [Pa] of the bed."""
        return self._bed_exchange.tau_c

    @property
    def porosity(self):
        """Bed porosity phi [-]."""
        return self._bed_exchange.porosity

    @property
    def boundary_positions(self):
        """Positions (nb, 3) [m] of the boundary particles (a copy)."""
        return self._bed.positions.copy()

    @property
    def particles(self):
        """The fluid particles as an ``xarray.Dataset`` over dimension ``particle``
        (sorted by the stable particle id, coordinate ``id``)."""
        st = self._store
        order = np.argsort(st.ids, kind="stable")
        pos, vel, rho = st["pos"][order], st["vel"][order], st["rho"][order]
        p = tait_pressure(rho, self._rho0, self._b) if len(st) else np.zeros(0)
        return particle_dataset({
            "x": (pos[:, 0], "m"), "y": (pos[:, 1], "m"), "z": (pos[:, 2], "m"),
            "u": (vel[:, 0], "m/s"), "v": (vel[:, 1], "m/s"), "w": (vel[:, 2], "m/s"),
            "density": (rho, "kg/m**3"), "pressure": (p, "Pa"),
            "concentration": (st["sed"][order] / self._vref, "1"),
            "mass": (np.full(len(st), self._mass), "kg"),
        }, st.ids[order])

    @property
    @documented(WATER_BUDGET, density=" at the reference density", escaped=" or out of the grid",
                losses=" (0: the 3D model loses no standing water)",
                grid=" (0 here: this model's ``surface_water__depth`` is an output only; its particles have "
                     "fixed volumes, so that it cannot give up a fraction of a node's water)")
    def water_budget(self):
        src = self._runoff.source
        return water_budget(with_particles=self._water["added"], runoff=src.added, given_by_grid=0.0,
                            at_outlets=self._water["outflow"] + src.passed, infiltrated=0.0, evaporated=0.0,
                            taken_by_grid=0.0, in_particles=len(self._store) * self._vref, in_node_stores=src.stored)

    @property
    @documented(SEDIMENT_BUDGET, bed="")
    def sediment_budget(self):
        b = self._bed_exchange.budget
        return sediment_budget(with_particles=b["added"], eroded=b["eroded"], at_outlets=b["outflow"],
                               deposited=b["deposited"], suspended=float(self._store["sed"].sum()))
