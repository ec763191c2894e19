"""The discharge record of the 2D model: the outlet hydrograph and the user's gauges.

:class:`GaugeRecord` integrates the discharges through the gauge lines
(:func:`landlab_sph.surface.gauge.line_flux_terms`, the user's lines and the
outlets' :func:`~landlab_sph.surface.gauge.outlet_fence`) over the sub-steps of
a step, trapezoidal in time, with the shift of the change of h over each
sub-step and the kernel volume that births and removals put across the lines
(:func:`~landlab_sph.surface.gauge.volume_moved_across`), and records their
means over the step.
"""

import math

import numpy as np
import xarray as xr

from landlab_sph.engine.nodes import WALL
from landlab_sph.surface.gauge import smoothing_length_changes, volume_moved_across

__all__ = ["GaugeRecord"]


class GaugeRecord:
    """The discharges through gauge lines, recorded once per step.

    Parameters
    ----------
    lines : ndarray (k, 4)
        The user's gauge segments x0, y0, x1, y1 [m]
        (:func:`landlab_sph.surface.gauge.check_segments`).
    fence : OutletFence
        The outlets' gauge lines and the zone behind them.

    Attributes
    ----------
    segments : ndarray (k + m, 4)
        The user's lines, then the outlets'.
    series : tuple of four lists
        Per step: its end time [s], the outlet discharge [m^3/s], the removal
        counted at the outlets [m^3/s] and (k per step) the user's gauges'
        discharges [m^3/s].
    zone_runoff : float
        Runoff [m^3] of the current step that fell on the zone behind the
        outlets' lines (it reaches an outlet without crossing a line).
    """

    def __init__(self, lines, fence):
        self.lines = lines
        self.fence = fence
        self.segments = np.vstack([lines, fence.segments])
        self.series = ([], [], [], [])
        self.zone_runoff = 0.0
        self._flow = np.zeros(self.segments.shape[0])
        self._q = None
        self.since = None

    def start(self):
        """A new step: no volume through the lines yet, no zone runoff."""
        self.zone_runoff = 0.0
        self._flow = np.zeros(self.segments.shape[0])  # volume through each gauge line [m^3]
        self._q = None  # discharges now [m^3/s]

    def runoff_into_zone(self, rate, target, node_kind, dx, dy, dt):
        """The runoff of ``dt`` [s] at ``rate`` [m/s at nodes], born at the nodes ``target``
        (:attr:`landlab_sph.engine.runoff.RunoffSource.target`), that reaches the zone."""
        into_zone = self.fence.zone.ravel()[target] & (node_kind.ravel() != WALL)
        self.zone_runoff = float(np.sum(rate[into_zone])) * dx * dy * dt

    def before_substep(self, discharges, since):
        """A sub-step starts: ``since`` (ids, h) of the particles now, kept as :attr:`since`
        (taken before ``discharges()``, whose force pass may change h), and the
        discharges [m^3/s] at the start of the first sub-step, from ``discharges()``."""
        self.since = since
        if self._q is None:
            self._q = discharges()

    def after_substep(self, q_end, dt, shift):
        """The discharges ``q_end`` [m^3/s] at the end of a sub-step of ``dt`` [s] and the
        ``shift`` [m^3] of the change of h in it: the volume through each line."""
        self._flow += 0.5 * (self._q + q_end) * dt - shift
        self._q = q_end

    def move(self, x, y, volume, h, kind):
        """Particles of ``volume`` [m^3] and smoothing length ``h`` [m] appear at x, y [m] (births: volume > 0)
        or leave there (removals: < 0): the kernel volume (of kernel ``kind``) they put across each line
        without crossing it (:func:`~landlab_sph.surface.gauge.volume_moved_across`)."""
        self._flow += volume_moved_across(self.segments, x, y, volume, h, kind)

    def flux_terms(self, store, line_flux_terms, since=None):
        """Flux [m^3/s] now through the user's lines, then the outlets', and the shift [m^3] of the change of h
        since ``since`` (ids, h) of the particle ``store``, (k + m, 2): ``line_flux_terms(store, segments, dh)``
        of the force pass of now (:func:`landlab_sph.surface.gauge.line_flux_terms`)."""
        if len(store) == 0:
            return np.zeros((self.segments.shape[0], 2))
        dh = np.zeros(len(store)) if since is None else smoothing_length_changes(*since, store.ids, store["h"])
        return line_flux_terms(store, self.segments, dh)

    def finish(self, time, dt, passed, removed):
        """Record the step of ``dt`` [s] ending at ``time`` [s]: the outlet discharge is the flow
        through the outlets' lines plus the zone runoff and the runoff ``passed`` [m^3] on outlet
        nodes; ``removed`` [m^3] is what the water budget counted out at the outlets."""
        n_user = self.lines.shape[0]
        flow = self._flow
        self.series[0].append(time)
        self.series[1].append((math.fsum(flow[n_user:]) + self.zone_runoff + passed) / dt)
        self.series[2].append(removed / dt)
        self.series[3].extend((flow[:n_user] / dt).tolist())

    def __len__(self):
        """The number of steps recorded."""
        return len(self.series[0])

    def trim(self, steps):
        """Forget every step after the first ``steps``."""
        for series, per_step in zip(self.series, (1, 1, 1, self.lines.shape[0])):
            del series[steps * per_step:]

    def hydrograph(self):
        """``time`` [s], ``discharge`` and ``removal`` [m^3/s] of each step, as arrays."""
        time, discharge, removal, _ = self.series
        return {"time": np.array(time), "discharge": np.array(discharge), "removal": np.array(removal)}

    def dataset(self):
        """The user's gauges as an :class:`xarray.Dataset`: ``discharge`` (time, gauge)
        [m^3/s], the mean over each step, with the segments' ends ``x0, y0, x1, y1`` [m]."""
        seg = self.lines
        q = np.array(self.series[3], dtype=float).reshape(len(self), seg.shape[0])
        coords = {"time": ("time", np.array(self.series[0]), {"units": "s"})}
        for k, name in enumerate(("x0", "y0", "x1", "y1")):
            coords[name] = ("gauge", seg[:, k].copy(), {"units": "m"})
        doc = "discharge through the segment, positive to the right of (x0, y0) -> (x1, y1), mean over the step"
        return xr.Dataset({"discharge": (("time", "gauge"), q, {"units": "m**3/s", "long_name": doc})},
                          coords=coords)
