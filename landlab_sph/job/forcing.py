"""What drives a flood run: storms, infiltration and hillslopes between storms.

User layer; each piece wraps a Landlab component:

* :func:`storm_sequence` lists the storms (a constant storm, or a Poisson
  sequence from ``PrecipitationDistribution``) as ``(duration, rate,
  interstorm)`` in SI units;
* :class:`GreenAmptRunoff` turns rain into runoff (``water__unit_flux_in``) with
  ``SoilInfiltrationGreenAmpt``;
* :func:`rainfall_to_runoff` writes ``water__unit_flux_in`` [m/s] from the
  ``rainfall__flux`` [mm/h] of ``PrecipitationDistribution`` (or
  ``SpatialPrecipitationDistribution``);
* :class:`Hillslope` moves ``topographic__elevation`` between storms with
  ``LinearDiffuser`` or ``TaylorNonLinearDiffuser``.
"""

import numpy as np
from landlab import NodeStatus, RasterModelGrid

__all__ = ["Storm", "storm_sequence", "GreenAmptRunoff", "Hillslope", "SECONDS_PER_YEAR", "rainfall_to_runoff"]

SECONDS_PER_YEAR = 365.25 * 86400.0
_MM_PER_H = 1e-3 / 3600.0  # m/s in 1 mm/h


def rainfall_to_runoff(grid):
    r"""Set ``water__unit_flux_in`` [m/s] at every node from the grid's ``rainfall__flux`` [mm/h].

    Neither ``PrecipitationDistribution`` nor ``SoilInfiltrationGreenAmpt``
    writes ``water__unit_flux_in``, the runoff rate the components read:
    ``PrecipitationDistribution`` writes the storm's intensity as
    ``rainfall__flux`` at the grid (one number, mm/h with its storm depths in
    mm and durations in hours), ``SpatialPrecipitationDistribution`` at the
    nodes (mm/h). This sets :math:`r = I / (3.6 \times 10^6)` [m/s] (all the
    rain runs off; infiltration is for the components' ``infiltration_rate``
    or a SoilInfiltrationGreenAmpt on the same grid, which takes from the
    shared ``surface_water__depth``), adding the field if it is missing.

    Parameters
    ----------
    grid : RasterModelGrid
        With ``rainfall__flux`` at the grid or at the nodes [mm/h].

    Returns
    -------
    ndarray
        The ``water__unit_flux_in`` field [m/s].

    Raises
    ------
    ValueError
        If ``rainfall__flux`` is on neither, or is negative or not finite.

    Examples
    --------
    36 mm/h is 1e-5 m/s:

    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3))
    >>> grid.at_grid["rainfall__flux"] = 36.0
    >>> float(rainfall_to_runoff(grid)[4])
    1e-05
    """
    if "rainfall__flux" in grid.at_node:
        intensity = np.asarray(grid.at_node["rainfall__flux"], dtype=float)
    elif "rainfall__flux" in grid.at_grid:
        intensity = np.full(grid.number_of_nodes, float(np.asarray(grid.at_grid["rainfall__flux"]).ravel()[0]))
    else:
        raise ValueError("rainfall__flux: expected a field at the grid (PrecipitationDistribution) or at the "
                         "nodes (SpatialPrecipitationDistribution) [mm/h], found none")
    if not np.all(np.isfinite(intensity)) or np.any(intensity < 0.0):
        raise ValueError("rainfall__flux: expected finite values >= 0 [mm/h]")
    if "water__unit_flux_in" not in grid.at_node:
        grid.add_zeros("water__unit_flux_in", at="node", units="m/s")
    rate = grid.at_node["water__unit_flux_in"]
    rate[:] = intensity / 3.6e6  # mm/h -> m/s, correctly rounded
    return rate


class Storm(tuple):
    """``(duration, rate, interstorm)``: rain of ``rate`` [m/s] for ``duration`` [s],
    then ``interstorm`` [s] of dry weather."""

    __slots__ = ()

    def __new__(cls, duration, rate, interstorm):
        return super().__new__(cls, (float(duration), float(rate), float(interstorm)))

    duration = property(lambda self: self[0])
    rate = property(lambda self: self[1])
    interstorm = property(lambda self: self[2])


def storm_sequence(storm, run_duration):
    """The storms of a scene's ``storm`` section, in SI units.

    Parameters
    ----------
    storm : dict
        ``{"kind": "constant", "intensity_mm_per_h", "duration_s", "start_s"}``
        or ``{"kind": "poisson", "mean_storm_duration_h",
        "mean_interstorm_duration_h", "mean_storm_depth_mm", "seed"}``
        (Landlab's PrecipitationDistribution, Eagleson 1978).
    run_duration : float
        Length of the run [s] (``run.duration_s``): a constant storm and the
        flow after it, or the span of the Poisson sequence.

    Returns
    -------
    list of Storm
        A constant storm gives a dry spell of ``start_s`` (as a zero-rate storm)
        and the storm, whose interstorm ends the run. A Poisson sequence is
        storm, interstorm, storm, ... drawn until ``run_duration``, the last
        one cut there, so that durations and interstorms add up to
        ``run_duration``.

    Examples
    --------
    >>> storm = {"kind": "constant", "intensity_mm_per_h": 36.0, "duration_s": 600.0, "start_s": 0.0}
    >>> [(s.duration, round(s.rate, 12), s.interstorm) for s in storm_sequence(storm, 1800.0)]
    [(600.0, 1e-05, 1200.0)]
    """
    if storm["kind"] == "constant":
        start, duration = storm["start_s"], storm["duration_s"]
        rate = storm["intensity_mm_per_h"] * _MM_PER_H
        rest = max(run_duration - start - duration, 0.0)
        seq = [Storm(start, 0.0, 0.0)] if start > 0.0 else []
        return seq + [Storm(min(duration, max(run_duration - start, 0.0)), rate, rest)]
    from landlab.components import PrecipitationDistribution

    pd = PrecipitationDistribution(
        None,
        mean_storm_duration=storm["mean_storm_duration_h"],
        mean_interstorm_duration=storm["mean_interstorm_duration_h"],
        mean_storm_depth=storm["mean_storm_depth_mm"],
        total_t=run_duration / 3600.0,
        random_seed=storm["seed"],
    )
    seq = []
    left = float(run_duration)  # [s] of the run not yet covered
    for duration_h, intensity in pd.yield_storm_interstorm_duration_intensity():
        if left <= 0.0:
            break
        span = min(3600.0 * duration_h, left)
        left -= span
        if intensity > 0.0 or not seq:
            seq.append(Storm(span, intensity * _MM_PER_H, 0.0))
        else:  # the interstorm after the last storm
            seq[-1] = Storm(seq[-1].duration, seq[-1].rate, seq[-1].interstorm + span)
    if left > 0.0:  # the generator stopped short of the run's end (round-off in hours): dry weather
        if not seq:
            seq.append(Storm(0.0, 0.0, left))
        else:
            seq[-1] = Storm(seq[-1].duration, seq[-1].rate, seq[-1].interstorm + left)
    return seq


class GreenAmptRunoff:
    """Rain minus Green-Ampt infiltration: the runoff rate at nodes.

    Infiltration runs on a twin grid of the same shape, so that its
    ``surface_water__depth`` (the rain of one step) is not the flood's
    ``surface_water__depth``. Only rain infiltrates; water already flowing as
    particles does not. That is this model's choice, kept because the flood's
    shared depth would change it: on the flood's grid (where
    SoilInfiltrationGreenAmpt may run too, ShallowWaterSPH taking what it
    infiltrates from the particles, ``taken_by_grid``) the soil would also take
    standing and flowing water, and rain still waiting in the runoff node
    stores (less than a particle's volume) is not in ``surface_water__depth``,
    so it could not infiltrate before it is born.

    Parameters
    ----------
    grid : RasterModelGrid
        The flood's grid (shape, spacing and node status are copied).
    hydraulic_conductivity_m_per_s : float
        Saturated hydraulic conductivity [m/s].
    initial_soil_moisture_content : float
        Initial volumetric soil moisture [-].
    soil_type : str
        Green-Ampt soil class (Rawls et al. 1983), e.g. ``"sandy loam"``.
    initial_infiltration_depth_m : float
        Water already infiltrated at the start [m] (> 0: sets the wetting front).

    Examples
    --------
    Rain of 36 mm/h on a soil of conductivity 1e-6 m/s: the soil takes part
    and the rest runs off; rain = infiltrated + runoff exactly.

    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3), xy_spacing=10.0)
    >>> ga = GreenAmptRunoff(grid, hydraulic_conductivity_m_per_s=1e-6)
    >>> runoff = ga.runoff_rate(1e-5, 60.0)
    >>> bool(0.0 < runoff[4] < 1e-5), abs(ga.rain - ga.infiltrated - 60.0 * 100.0 * runoff.sum()) < 1e-15
    (True, True)
    """

    def __init__(
        self,
        grid,
        *,
        hydraulic_conductivity_m_per_s=5e-6,
        initial_soil_moisture_content=0.15,
        soil_type="sandy loam",
        initial_infiltration_depth_m=0.01,
    ):
        from landlab.components import SoilInfiltrationGreenAmpt

        twin = RasterModelGrid(grid.shape, xy_spacing=(grid.dx, grid.dy))
        twin.status_at_node[:] = grid.status_at_node
        self._depth = twin.add_zeros("surface_water__depth", at="node")
        self._soil = twin.add_full("soil_water_infiltration__depth", initial_infiltration_depth_m, at="node")
        self._area = np.where(grid.status_at_node == NodeStatus.CLOSED, 0.0, grid.dx * grid.dy)
        self._ga = SoilInfiltrationGreenAmpt(
            twin,
            hydraulic_conductivity=hydraulic_conductivity_m_per_s,
            initial_soil_moisture_content=initial_soil_moisture_content,
            soil_type=soil_type,
            surface_water_minimum_depth=1e-12,
        )
        self.rain = 0.0
        self.infiltrated = 0.0

    def runoff_rate(self, rain_rate, dt):
        """Runoff rate [m/s] at nodes for rain of ``rain_rate`` [m/s] over ``dt`` [s]."""
        rain = np.broadcast_to(np.asarray(rain_rate, dtype=float), self._depth.shape) * dt
        before = self._soil.copy()
        self._depth[:] = rain
        self._ga.run_one_step(dt)
        taken = self._soil - before
        self.rain += float(np.sum(rain * self._area))
        self.infiltrated += float(np.sum(taken * self._area))
        return np.clip(rain - taken, 0.0, None) / dt


class Hillslope:
    """Soil creep on ``topographic__elevation`` between storms.

    Parameters
    ----------
    grid : RasterModelGrid
        The flood's grid; its ``topographic__elevation`` is changed in place.
    kind : {"linear", "taylor"}
        ``LinearDiffuser`` (q = -D grad z) or ``TaylorNonLinearDiffuser``
        (Ganti et al. 2012, with critical slope ``slope_crit``).
    diffusivity_m2_per_yr : float
        Hillslope diffusivity D [m^2/yr].
    slope_crit : float, optional
        Critical slope S_c [-] (``taylor`` only).
    """

    def __init__(self, grid, *, kind="linear", diffusivity_m2_per_yr=0.01, slope_crit=1.0):
        from landlab.components import LinearDiffuser, TaylorNonLinearDiffuser

        if kind == "linear":
            self._diffuser = LinearDiffuser(grid, linear_diffusivity=diffusivity_m2_per_yr)
        elif kind == "taylor":
            self._diffuser = TaylorNonLinearDiffuser(
                grid, linear_diffusivity=diffusivity_m2_per_yr, slope_crit=slope_crit, dynamic_dt=True
            )
        else:
            raise ValueError(f"hillslope.kind: expected 'linear' or 'taylor', got {kind!r}")
        self._grid = grid

    def run(self, duration_s):
        """Creep for ``duration_s`` seconds (Landlab's diffusers sub-step as they need)."""
        if duration_s > 0.0:
            self._diffuser.run_one_step(duration_s / SECONDS_PER_YEAR)
