"""DEMs into Landlab grids: reading, boundaries and outlets, channel routing.

User layer. :func:`read_dem` reads an ESRI ASCII grid (``landlab.io.esri_ascii``)
or a netCDF raster (xarray) into a :class:`~landlab.RasterModelGrid` with
``topographic__elevation`` at nodes; cells holding the NODATA value become
CLOSED nodes. :func:`set_outlets` opens the outlets, and
:func:`channel_routing` gives the flow receivers and channel mask that
:class:`landlab_sph.engine.runoff.RunoffSource` needs in channel mode.
:func:`coarsen_dem` turns a fine DEM into a coarse grid and the effective
Manning n of its unresolved relief (:mod:`landlab_sph.surface.roughness`).
"""

import warnings
from pathlib import Path

import numpy as np
from landlab import NodeStatus, RasterModelGrid

__all__ = ["read_dem", "read_node_raster", "set_outlets", "channel_routing", "bundled_dem", "coarsen_dem", "DATA_DIR"]

DEFAULT_NODATA = -9999.0


def _read_esri_ascii(path):
    from landlab.io import esri_ascii

    text = Path(path).read_text()
    header = esri_ascii.parse(text)
    grid = esri_ascii.loads(text, name="topographic__elevation", at="node")
    return grid, header.get("nodata_value")


def _read_netcdf(path, variable):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        if variable not in ds:
            raise ValueError(f"dem.variable: {variable!r} is not in {path} (variables: {sorted(ds.data_vars)})")
        da = ds[variable].squeeze()
        if da.ndim != 2:
            raise ValueError(f"dem.variable: {variable!r} in {path} has {da.ndim} dimensions, expected 2 (y, x)")
        ydim, xdim = da.dims
        x = np.asarray(ds[xdim] if xdim in ds.coords else np.arange(da.shape[1]), dtype=float)
        y = np.asarray(ds[ydim] if ydim in ds.coords else np.arange(da.shape[0]), dtype=float)
        z = np.asarray(da.values, dtype=float)
        nodata = da.attrs.get("_FillValue", da.encoding.get("_FillValue"))
    if y.size > 1 and y[1] < y[0]:  # north-up rasters: flip to Landlab's node order
        y, z = y[::-1], z[::-1]
    dx = float(x[1] - x[0]) if x.size > 1 else 1.0
    dy = float(y[1] - y[0]) if y.size > 1 else dx
    if not (np.allclose(np.diff(x), dx) and np.allclose(np.diff(y), dy)) or abs(dx - dy) > 1e-9 * dx:
        raise ValueError(f"dem.path: {path} is not a regular raster with square cells")
    grid = RasterModelGrid(z.shape, xy_spacing=dx, xy_of_lower_left=(x[0], y[0]))
    z = np.where(np.isnan(z), DEFAULT_NODATA if nodata is None else nodata, z)
    grid.add_field("topographic__elevation", z.ravel(), at="node")
    return grid, nodata


def read_dem(path, *, format="auto", variable="topographic__elevation", nodata=None):
    """Read a DEM into a raster grid; NODATA cells become CLOSED nodes.

    Parameters
    ----------
    path : str or Path
        ESRI ASCII (``.asc``) or netCDF (``.nc``) file.
    format : {"auto", "esri_ascii", "netcdf"}, optional
        File format; ``auto`` chooses by the file's extension.
    variable : str, optional
        The elevation variable of a netCDF file.
    nodata : float, optional
        Value of missing cells [m]; default the file's own, else -9999.

    Returns
    -------
    grid : RasterModelGrid
        With ``topographic__elevation`` [m] at nodes; missing cells are CLOSED
        and their elevation is set to the lowest valid elevation.
    missing : (n_nodes,) bool array
        True at the missing (NODATA) nodes.
    """
    path = Path(path)
    if format == "auto":
        format = "netcdf" if path.suffix.lower() in (".nc", ".nc4", ".netcdf") else "esri_ascii"
    if format == "esri_ascii":
        grid, file_nodata = _read_esri_ascii(path)
    elif format == "netcdf":
        grid, file_nodata = _read_netcdf(path, variable)
    else:
        raise ValueError(f"dem.format: expected 'auto', 'esri_ascii' or 'netcdf', got {format!r}")
    if nodata is None:
        nodata = DEFAULT_NODATA if file_nodata is None else float(file_nodata)
    z = grid.at_node["topographic__elevation"]
    missing = (z == nodata) | ~np.isfinite(z)
    if missing.all():
        raise ValueError(f"dem.path: every cell of {path} is NODATA ({nodata})")
    grid.status_at_node[missing] = NodeStatus.CLOSED
    z[missing] = z[~missing].min()
    return grid, missing


def read_node_raster(path, grid, key, *, format="auto", variable=None):
    """Values at ``grid``'s nodes from a raster file of the same nodes (a map of
    Manning's n, an erosion coefficient, ...), read as :func:`read_dem` reads a DEM.

    Parameters
    ----------
    path : str or Path
        ESRI ASCII (``.asc``) or netCDF (``.nc``) file, of the grid's shape,
        spacing and lower-left node.
    grid : RasterModelGrid
        The grid (from :func:`read_dem`).
    key : str
        The scene key it is read for (``sph.mannings_n``), first word of every error.
    format : {"auto", "esri_ascii", "netcdf"}, optional
        File format; ``auto`` chooses by the file's extension.
    variable : str, optional
        The netCDF variable (default: the last word of ``key``).

    Returns
    -------
    (n_nodes,) float array
        The values; NODATA cells are 0 at CLOSED nodes (never read) and NaN
        elsewhere (which the component refuses, naming the node).

    Raises
    ------
    ValueError
        Naming ``key``: a file that cannot be read, or one whose nodes are not
        the grid's.
    """
    path = Path(path)
    variable = key.rsplit(".", 1)[-1] if variable is None else variable
    if format == "auto":
        format = "netcdf" if path.suffix.lower() in (".nc", ".nc4", ".netcdf") else "esri_ascii"
    try:
        if format == "esri_ascii":
            raster, nodata = _read_esri_ascii(path)
        else:
            raster, nodata = _read_netcdf(path, variable)
    except Exception as err:  # any reader's failure: a file that is not such a raster
        text = " ".join(str(err).split()).replace("dem.", f"{key}.")
        raise ValueError(f"{key}.path: cannot read {str(path)!r} as a raster (format {format}): {text}") from None
    same = (raster.shape == grid.shape and np.isclose(raster.dx, grid.dx)
            and np.isclose(raster.x_of_node[0], grid.x_of_node[0])
            and np.isclose(raster.y_of_node[0], grid.y_of_node[0]))
    if not same:
        raise ValueError(
            f"{key}.path: {path} has {raster.shape} nodes of spacing {raster.dx:g} from "
            f"({raster.x_of_node[0]:g}, {raster.y_of_node[0]:g}); the DEM has {grid.shape} of {grid.dx:g} from "
            f"({grid.x_of_node[0]:g}, {grid.y_of_node[0]:g})"
        )
    values = np.array(raster.at_node["topographic__elevation"], dtype=float)
    nodata = DEFAULT_NODATA if nodata is None else float(nodata)
    missing = (values == nodata) | ~np.isfinite(values)
    closed = grid.status_at_node == NodeStatus.CLOSED
    values[missing] = np.where(closed[missing], 0.0, np.nan)
    return values


def set_outlets(grid, outlet, missing=None):
    """Make the grid's perimeter walls except the outlets; return the outlet nodes.

    Parameters
    ----------
    grid : RasterModelGrid
        The grid; its NODATA nodes are already CLOSED.
    outlet : dict
        ``{"kind": "lowest_boundary"}``: the lowest open node next to the closed
        perimeter or the NODATA region (Landlab's
        ``set_watershed_boundary_condition``); ``{"kind": "nodes", "nodes": [...]}``:
        these nodes; ``{"kind": "edges", "edges": [...]}``: the open nodes on
        these perimeter edges (``left``, ``right``, ``top``, ``bottom``).
    missing : (n_nodes,) bool array, optional
        NODATA nodes (default: none).

    Returns
    -------
    (k,) int array
        The FIXED_VALUE outlet nodes.
    """
    n = grid.number_of_nodes
    missing = np.zeros(n, dtype=bool) if missing is None else np.asarray(missing, dtype=bool)
    kind = outlet["kind"]
    if kind == "lowest_boundary":
        z = grid.at_node["topographic__elevation"]
        sentinel = float(z[~missing].min()) - 1.0  # a value no valid node has
        marked = np.where(missing, sentinel, z)
        outlets = grid.set_watershed_boundary_condition(marked, nodata_value=sentinel, return_outlet_id=True)
        return np.atleast_1d(np.asarray(outlets, dtype=int))
    grid.status_at_node[grid.boundary_nodes] = NodeStatus.CLOSED
    if kind == "nodes":
        nodes = np.asarray(outlet["nodes"], dtype=int)
        if nodes.size and (nodes.max() >= n):
            raise ValueError(f"outlet.nodes: node ids must be < {n} (number of nodes)")
        if np.any(missing[nodes]):
            raise ValueError("outlet.nodes: an outlet node is a NODATA cell")
    elif kind == "edges":
        nodes = np.concatenate([grid.nodes_at_edge(e) for e in outlet["edges"]])
        nodes = np.unique(nodes[~missing[nodes]])
        if nodes.size == 0:
            raise ValueError("outlet.edges: no valid (non-NODATA) node on these edges")
    else:
        raise ValueError(f"outlet: unknown kind {kind!r}")
    grid.status_at_node[nodes] = NodeStatus.FIXED_VALUE
    return nodes


def channel_routing(grid, channel_area_threshold, *, depression_finder=None, recompute=False):
    """Flow receivers and the channel mask, for runoff births in channel mode.

    Uses the grid's ``flow__receiver_node`` and ``drainage_area`` when present
    (the user's FlowAccumulator already ran; they are read, never written);
    otherwise runs ``FlowAccumulator(flow_director="D8")`` on a private twin
    of the grid (:func:`routing_twin`: same shape, spacing, origin, node
    status and elevation), so that the grid's fields are left as they are
    (no routing field is added, ``surface_water__discharge`` is untouched).

    Parameters
    ----------
    grid : RasterModelGrid
        With ``topographic__elevation`` at nodes.
    channel_area_threshold : float
        Drainage area [m^2] at and above which a node is a channel node.
    depression_finder : str, optional
        Passed to FlowAccumulator (e.g. ``"DepressionFinderAndRouter"``) so
        that water is routed through pits of an unfilled DEM.
    recompute : bool, optional
        Route on the twin even if the grid has routing fields (after the bed changed).

    Returns
    -------
    receiver : (n_nodes,) int array
        The (steepest) receiver of each node.
    is_channel : (n_nodes,) bool array
        Drainage area >= threshold, at open nodes.

    Examples
    --------
    A tilted 4 x 5 raster draining to its right edge: with a threshold of two
    cells the two right-most core columns are channels, and the grid gains no field.

    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 5))
    >>> _ = grid.add_field("topographic__elevation", 10.0 - grid.x_of_node, at="node")
    >>> grid.set_closed_boundaries_at_grid_edges(False, True, True, True)
    >>> receiver, is_channel = channel_routing(grid, 2.0)
    >>> is_channel.reshape(grid.shape)[1:3].astype(int).tolist()
    [[0, 0, 1, 1, 1], [0, 0, 1, 1, 1]]
    >>> list(grid.at_node)
    ['topographic__elevation']
    """
    threshold = float(channel_area_threshold)
    if not (np.isfinite(threshold) and threshold > 0.0):
        raise ValueError(f"channel_area_threshold: expected a finite number > 0 [m^2], got {channel_area_threshold!r}")
    routed = grid
    if recompute or "flow__receiver_node" not in grid.at_node or "drainage_area" not in grid.at_node:
        from landlab.components import FlowAccumulator

        kwds = {} if depression_finder is None else {"depression_finder": depression_finder}
        routed = routing_twin(grid)
        FlowAccumulator(routed, flow_director="D8", **kwds).run_one_step()
    receiver = np.asarray(routed.at_node["flow__receiver_node"])
    if receiver.ndim == 2:  # multiple-flow directors: keep the steepest receiver
        share = np.asarray(routed.at_node["flow__receiver_proportions"])
        receiver = receiver[np.arange(receiver.shape[0]), np.argmax(share, axis=1)]
    receiver = np.where(receiver < 0, np.arange(receiver.size), receiver).astype(np.int64)
    area = np.asarray(routed.at_node["drainage_area"], dtype=float)
    is_channel = (area >= threshold) & (grid.status_at_node != NodeStatus.CLOSED)
    return receiver, is_channel


def routing_twin(grid):
    """A new RasterModelGrid like ``grid`` (shape, spacing, origin, node
    status) holding only a copy of its ``topographic__elevation``: where the
    channel routing runs a FlowAccumulator without touching the user's grid."""
    twin = RasterModelGrid(grid.shape, xy_spacing=(float(grid.dx), float(grid.dy)),
                           xy_of_lower_left=(float(grid.x_of_node[0]), float(grid.y_of_node[0])))
    twin.status_at_node = np.asarray(grid.status_at_node).copy()
    twin.add_field("topographic__elevation", np.array(grid.at_node["topographic__elevation"], dtype=float),
                   at="node")
    return twin


DATA_DIR = Path(__file__).resolve().parent.parent / "data"
"""Package data: the DEMs from Landlab's tutorials (MIT) listed in its README.md."""


def bundled_dem(name):
    """Path of a DEM shipped with the package (``landlab_sph/data/``), e.g.
    ``"hugo_site_filled.asc"`` or ``"west_bijou_gully.asc"``."""
    path = DATA_DIR / name
    if not path.is_file():
        known = sorted(p.name for p in DATA_DIR.glob("*.asc"))
        raise FileNotFoundError(f"dem: {name!r} is not a bundled DEM (bundled: {known})")
    return path


def coarsen_dem(grid, factor, mannings_n, depth, *, direction=None):
    """A coarse grid of a fine DEM's block means and the effective Manning n at its nodes.

    The fine grid is cut to whole blocks of ``factor x factor`` nodes (the
    last rows and columns that do not fill a block are dropped); coarse node
    (i, j) sits at the centre of block (i, j), so that its cell is the union of
    the block's fine cells. A block holding a CLOSED fine node (a wall or
    NODATA) gives a CLOSED coarse node with the bare n; the other coarse nodes
    are CORE. Elevation: the block mean; n: the effective n of the block's
    relief at the mean water depth ``depth``
    (:func:`landlab_sph.surface.roughness.effective_mannings_n`).

    Parameters
    ----------
    grid : RasterModelGrid
        Fine grid with ``topographic__elevation`` at nodes.
    factor : int
        Coarse spacing / fine spacing, >= 1.
    mannings_n : float
        Bare-bed n of the fine model [s/m^(1/3)], > 0.
    depth : float or array
        Mean water depth [m] at which the friction is wanted (one value, or
        one per coarse node in the coarse grid's shape).
    direction : (2,) array_like, optional
        Flow direction for every block; default each block's downslope direction.

    Returns
    -------
    coarse : RasterModelGrid
        With ``topographic__elevation`` [m] at nodes.
    n_at_node : (coarse.number_of_nodes,) array
        Effective Manning n [s/m^(1/3)].
    """
    from landlab_sph.surface.roughness import block_mean, effective_mannings_n

    if not isinstance(grid, RasterModelGrid):
        raise TypeError(f"grid: coarsen_dem needs a RasterModelGrid, got {type(grid).__name__}")
    if "topographic__elevation" not in grid.at_node:
        raise ValueError("topographic__elevation: required field missing at nodes")
    factor = int(factor)
    if factor < 1:
        raise ValueError(f"factor: expected an integer >= 1, got {factor!r}")
    ny, nx = grid.shape
    ry, rx = ny // factor, nx // factor
    if ry < 1 or rx < 1:
        raise ValueError(f"factor: {factor} is larger than the grid's shape {grid.shape}")
    z = np.asarray(grid.at_node["topographic__elevation"], dtype=float).reshape(ny, nx)[: ry * factor, : rx * factor]
    closed = (np.asarray(grid.status_at_node) == NodeStatus.CLOSED).reshape(ny, nx)[: ry * factor, : rx * factor]
    blocked = closed.reshape(ry, factor, rx, factor).any(axis=(1, 3))
    if closed.any():  # walls' elevations are not relief: give them their block's open mean
        z = z.copy()
        filled = np.where(closed, np.nan, z).reshape(ry, factor, rx, factor)
        with warnings.catch_warnings():  # all-wall blocks: NaN, filled below
            warnings.simplefilter("ignore", RuntimeWarning)
            fill = np.nanmean(filled, axis=(1, 3))
        fill = np.where(np.isfinite(fill), fill, np.nanmean(np.where(closed, np.nan, z)))
        big = np.repeat(np.repeat(fill, factor, axis=0), factor, axis=1)
        z = np.where(closed, big, z)
    dx = float(grid.dx)
    origin = (float(grid.x_of_node[0]) + 0.5 * (factor - 1) * dx, float(grid.y_of_node[0]) + 0.5 * (factor - 1) * dx)
    coarse = RasterModelGrid((ry, rx), xy_spacing=factor * dx, xy_of_lower_left=origin)
    coarse.add_field("topographic__elevation", block_mean(z, factor).ravel(), at="node")
    n = effective_mannings_n(z, factor, mannings_n, depth, direction=direction)
    n = np.where(blocked, float(mannings_n), n)
    status = np.full(coarse.number_of_nodes, NodeStatus.CORE, dtype=np.uint8)
    status[blocked.ravel()] = NodeStatus.CLOSED
    coarse.status_at_node = status
    return coarse, n.ravel()

