"""The checked settings of a ShallowWaterSPH, read at the door.

:func:`shallow_water_settings` checks every keyword of the constructor (with
:mod:`landlab_sph.components._checks`) before anything is added to the grid, so
that bad input raises a ``ValueError`` naming the parameter and leaves the grid
untouched, and fills in the defaults that depend on other settings.
"""

from landlab import RasterModelGrid

from landlab_sph.components import _checks as checks
from landlab_sph.components._surface_sediment import sediment_keywords
from landlab_sph.engine.kernels import KERNEL_CODES, kernel_code
from landlab_sph.surface.gauge import check_segments

__all__ = ["shallow_water_settings"]

_SEDIMENT = ("erosion_coefficient", "critical_shear_stress", "erosion_exponent", "grain_size", "sediment_density",
             "settling_velocity", "sediment_diffusivity", "porosity", "morphological_factor", "bed_change_fraction",
             "near_bed_factor", "bed_exchange")


def shallow_water_settings(grid, p):
    """The settings of a ShallowWaterSPH on ``grid`` from its keywords ``p`` (name -> value), checked.

    Defaults: ``particle_spacing`` dx / 2 [m]; ``max_smoothing_length`` 4 eta s [m];
    ``runoff_particle_volume`` 0.1 m s^2 [m^3] (s the particle spacing, eta the smoothing factor).

    Returns
    -------
    dict
        The component's attributes (``dx, dy, spacing, mannings, n_node, cfl, eta, alpha, h_max, kind, skin, list_steps,
        g``), and ``initial_depth`` (the grid's ``surface_water__depth`` or None), ``sediment`` (the keywords of
        :class:`~landlab_sph.components._surface_sediment.SurfaceSedimentExchange`), ``threshold`` [m^2],
        ``volume`` [m^3], ``seed`` and ``gauge_lines`` [m].

    Raises
    ------
    TypeError
        If ``grid`` is not a RasterModelGrid.
    ValueError
        Naming the field or parameter, if a value is out of its range.
    """
    if not isinstance(grid, RasterModelGrid):
        raise TypeError(f"grid: ShallowWaterSPH needs a RasterModelGrid, got {type(grid).__name__}")
    if "topographic__elevation" not in grid.at_node:
        raise ValueError("topographic__elevation: required field missing at nodes")
    checks.node_field(grid, "topographic__elevation")
    s = {"initial_depth": checks.node_field(grid, "surface_water__depth", lo=0.0)}
    checks.node_field(grid, "soil__depth", lo=0.0)
    s["dx"], s["dy"] = float(grid.dx), float(grid.dy)
    s["spacing"] = checks.number("particle_spacing", 0.5 * s["dx"] if p["particle_spacing"] is None
                                 else p["particle_spacing"], lo=0.0, lo_open=True, units="m")
    s["mannings"] = checks.NodeParameter("mannings_n", p["mannings_n"], grid, units="s/m**(1/3)")
    s["n_node"] = s["mannings"].at_node()
    s["cfl"] = checks.number("cfl", p["cfl"], lo=0.0, hi=1.0, lo_open=True)
    s["eta"] = checks.number("smoothing_factor", p["smoothing_factor"], lo=1.0, hi=2.0)
    s["alpha"] = checks.number("artificial_viscosity", p["artificial_viscosity"], lo=0.0)
    s["h_max"] = checks.number(
        "max_smoothing_length", 4.0 * s["eta"] * s["spacing"] if p["max_smoothing_length"] is None
        else p["max_smoothing_length"], lo=0.0, lo_open=True, units="m",
    )
    s["kind"] = kernel_code(checks.choice("kernel", p["kernel"], sorted(KERNEL_CODES)))
    s["skin"] = checks.number("neighbour_skin", p["neighbour_skin"], lo=0.0)
    s["list_steps"] = checks.number("neighbour_steps", p["neighbour_steps"], lo=0.0)
    s["g"] = checks.number("gravity", p["gravity"], lo=0.0, lo_open=True, units="m/s**2")
    s["sediment"] = sediment_keywords(grid, **{name: p[name] for name in _SEDIMENT})
    s["threshold"] = checks.number("channel_area_threshold", p["channel_area_threshold"], lo=0.0, lo_open=True,
                                   units="m**2", allow_none=True)
    s["volume"] = checks.number(
        "runoff_particle_volume", 0.1 * s["spacing"]**2 if p["runoff_particle_volume"] is None
        else p["runoff_particle_volume"], lo=0.0, lo_open=True, units="m**3",
    )
    s["seed"] = checks.integer("seed", p["seed"], lo=0, allow_none=True)
    s["gauge_lines"] = check_segments([] if p["gauges"] is None else p["gauges"])
    return s
