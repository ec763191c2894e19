"""Pair lists kept over several sub-steps (landlab_sph.surface.swe_pairs) against a
brute-force search at the current positions, and against rebuilding every step."""

import numpy as np
import pytest

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.engine.kernels import SUPPORT
from landlab_sph.problems.setups import closed_box, lattice
from landlab_sph.surface.walls import mirror_ghosts


def dam_break(skin, outlet=False):
    """A 4 m square of 1 m water in the corner of a closed bumpy box (walls on two
    sides of the reservoir, a concave corner, a fast front); with ``outlet`` the
    box is 6.5 m long and its whole far edge is open, so particles leave (and no
    wall ends inside the water: at a convex wall corner the ghosts of a kept
    build, made at the build's positions, can differ from a fresh build's)."""
    shape = (24, 14) if outlet else (24, 24)
    grid = closed_box(shape, 0.5, (0.0, 0.0), lambda x, y: 0.02 * np.sin(x) * np.cos(y))
    if outlet:
        grid.status_at_node[grid.x_of_node == grid.x_of_node.max()] = 1  # FIXED_VALUE
    sph = ShallowWaterSPH(grid, mannings_n=0.02, neighbour_skin=skin)
    x, y = lattice(0.3, 4.3, 0.3, 4.3, 0.25)
    sph.add_particles(x, y, 1.0 * 0.25**2)
    return sph


def sub_steps(sph, n):
    """``n`` sub-steps inside one call (the lists are kept only within a call)."""
    dt = sph.calc_time_step()
    sph.run_one_step(n * dt * 0.999)


def listed_pairs(lists, h):
    """Per real particle (row): the set of (source particle, flip) it is paired
    with within the support max(2 h_i, 2 h_j), from the lists ``lists`` (rows in
    their order, ``h`` per row)."""
    first, count, nbr = lists.pairs
    spos = lists.search[0]
    source = lists.row_of_slot  # row of each sorted entry (the source of a ghost)
    flip = lists.flip_of_slot.astype(np.int64)
    alive = lists.volume > 0.0  # entries of particles that left have no volume
    out = []
    for k in range(first.size):
        j = nbr[first[k] : first[k] + count[k]]
        r = np.hypot(spos[lists.slots[k], 0] - spos[j, 0], spos[lists.slots[k], 1] - spos[j, 1])
        inside = (r < SUPPORT * np.maximum(h[k], h[source[j]])) & alive[j]
        out.append({(int(s), int(f)) for s, f in zip(source[j][inside], flip[j][inside])})
    return out


def ghost_maps(x, y, gx, gy, gsrc, gflip):
    """Each ghost's map from its source, per axis: the mirror line (reflected
    axis) or the translation [m], and the map's inverse (the same line, the
    opposite translation)."""
    maps, inverses = [], []
    for g in range(gx.size):
        m, inv = [int(gflip[g])], [int(gflip[g])]
        for bit, a, b in ((1, gx[g], x[gsrc[g]]), (2, gy[g], y[gsrc[g]])):
            value = 0.5 * (a + b) if gflip[g] & bit else a - b
            m.append(round(value, 9))
            inv.append(round(value if gflip[g] & bit else -value, 9) + 0.0)
        maps.append(tuple(m))
        inverses.append(tuple(inv))
    return maps, inverses


def brute_pairs(x, y, h, walls):
    """The same sets from the positions ``x, y`` and a fresh set of ghosts
    (mirrors across the faces within 2 h of each particle), a ghost T(q)
    paired with p only where p has the ghost T^-1(p) (mutual pairs)."""
    gx, gy, gsrc, gflip = mirror_ghosts(x, y, SUPPORT * h, *walls)
    px, py = np.concatenate([x, gx]), np.concatenate([y, gy])
    source = np.concatenate([np.arange(x.size), gsrc])
    flip = np.concatenate([np.zeros(x.size, dtype=np.int64), gflip])
    r = np.hypot(x[:, None] - px[None], y[:, None] - py[None])
    inside = r < SUPPORT * np.maximum(h[:, None], h[source][None])
    maps, inverses = ghost_maps(x, y, gx, gy, gsrc, gflip)
    own = [set() for _ in range(x.size)]
    for g in range(gx.size):
        own[gsrc[g]].add(maps[g])
    for g in range(gx.size):
        inside[:, x.size + g] &= np.array([inverses[g] in own[p] for p in range(x.size)])
    return [{(int(s), int(f)) for s, f in zip(source[row], flip[row])} for row in inside]


def rows_missing_pairs(lists, x, y, h, walls):
    got, ref = listed_pairs(lists, h), brute_pairs(x, y, h, walls)
    return [k for k in range(len(ref)) if not ref[k] <= got[k]]


def test_lists_hold_every_pair_while_motion_and_growth_stay_within_the_allowance():
    """The lists' guarantee, directly: after each particle has moved by up to its
    allowance and its smoothing length has grown to up to :meth:`limits` (the
    cap's support plus what the motion left of the allowance), every pair within
    max(2 h_i, 2 h_j), wall images included, is in the lists; one particle moved
    past its allowance makes :meth:`limits` refuse the lists."""
    from landlab_sph.surface.swe_pairs import SurfacePairs
    from landlab_sph.engine.nodes import classify_nodes

    rng = np.random.default_rng(7)
    grid = closed_box((12, 12), 1.0, (0.0, 0.0), lambda x, y: 0.0 * x)
    walls = (classify_nodes(grid.status_at_node, grid.shape), 0.0, 0.0, 1.0, 1.0)
    n = 500
    h_cap = 0.3 * np.exp(0.3 * rng.standard_normal(n))
    allowance = 0.4 * h_cap * rng.random(n) ** 2
    allowance[::7] = 0.0  # at rest: no allowance at all
    margin = allowance.max()
    x, y = rng.uniform(0.5 + margin, 10.5 - margin, (2, n))  # inside the open cells, before and after
    ids = np.arange(n)
    lists = SurfacePairs(x, y, h_cap, allowance, np.ones(n), ids, walls)
    x, y, allowance, ids = x[lists.real], y[lists.real], allowance[lists.real], ids[lists.real]
    angle, part = 2.0 * np.pi * rng.random(n), rng.random(n)
    x1, y1 = x + part * allowance * np.cos(angle), y + part * allowance * np.sin(angle)
    limit = lists.limits(ids, x1, y1)
    assert limit is not None
    np.testing.assert_allclose(limit, h_cap[lists.real] + (1.0 - part) * allowance / SUPPORT, rtol=1e-12)
    lists.move(x1, y1)
    for growth in (0.7 + 0.3 * rng.random(n), np.ones(n)):  # up to the limit
        assert not rows_missing_pairs(lists, x1, y1, growth * limit, walls)
    assert rows_missing_pairs(lists, x1, y1, 1.1 * limit, walls)  # past it, pairs are missing
    k = int(np.argmax(allowance))
    x1[k] = x[k] + 1.001 * allowance[k]
    y1[k] = y[k]
    assert lists.limits(ids, x1, y1) is None


@pytest.mark.parametrize("outlet", [False, True], ids=["closed", "outlet"])
def test_kept_lists_hold_every_pair_of_the_current_positions(outlet):
    sph = dam_break(skin=0.2, outlet=outlet)
    moved, left = [], []
    for _ in range(4):
        sub_steps(sph, 1)  # one sub-step per call: a fresh build, then...
        sub_steps(sph, 25)  # ...25 sub-steps in one call, the lists kept while valid
        st = sph._store
        missing = rows_missing_pairs(sph._forces.lists, st["x"], st["y"], st["h"], sph._walls)
        assert not missing, f"pairs missing from the kept lists of {len(missing)} particles"
        # the check is only worth something if lists were actually kept: the
        # positions at the last build differ from the current ones, and (with
        # the outlet) particles left while they were kept
        lists = sph._forces.lists
        moved.append(np.hypot(sph._store["x"] - lists._x0, sph._store["y"] - lists._y0).max())
        left.append(lists.slots.size < lists.n_sorted - lists.gslots.size)
    assert sum(m > 0.0 for m in moved) >= 3, moved
    if outlet:
        assert sph.water_budget["removed"] > 0.0 and any(left)


@pytest.mark.parametrize("outlet", [False, True], ids=["closed", "outlet"])
def test_results_do_not_depend_on_the_skin_beyond_round_off(outlet):
    """A dam break against two walls and a concave corner on a bumpy bed: the
    trajectories with kept lists and with lists rebuilt every sub-step agree to
    round-off, also with an outlet, where particles leave while the lists are
    kept (the ghosts are made wherever a neighbour's support reaches them,
    :func:`landlab_sph.surface.walls.ghost_radius`, so the thin water left near
    the walls sees the same images with and without skin: before, 4e-6 m apart
    after 60 sub-steps)."""
    a, b = dam_break(skin=0.0, outlet=outlet), dam_break(skin=0.3, outlet=outlet)
    for _ in range(6):
        sub_steps(a, 10)
        sub_steps(b, 10)
    assert a._store["x"].max() > 5.0  # the front has left the reservoir
    assert a.number_of_particles == b.number_of_particles
    assert np.array_equal(np.sort(a._store.ids), np.sort(b._store.ids))
    oa, ob = np.argsort(a._store.ids), np.argsort(b._store.ids)
    for name in ("x", "y", "vx", "vy", "h", "depth"):
        scale = np.abs(a._store[name]).max()
        atol = 1e-11 * scale
        np.testing.assert_allclose(b._store[name][ob], a._store[name][oa], rtol=0, atol=atol, err_msg=name)
    ba, bb = a.water_budget, b.water_budget
    for key in ba:
        assert bb[key] == pytest.approx(ba[key], rel=1e-12, abs=1e-12 * ba["added"]), key
    assert (ba["removed"] > 0.0) == outlet


@pytest.mark.parametrize("name", ["neighbour_skin", "neighbour_steps"])
@pytest.mark.parametrize("value", [-0.1, np.nan, np.inf])
def test_a_bad_skin_or_list_lifetime_is_refused(name, value):
    grid = closed_box((6, 6), 1.0, (0.0, 0.0), lambda x, y: 0.0 * x)
    with pytest.raises(ValueError, match=name):
        ShallowWaterSPH(grid, **{name: value})


def test_pair_table_matches_its_definition():
    """The fused table of pair_forces' columns against the columns built one by
    one from the per-particle arrays (ghosts take their source's values, with
    the mirrored velocity components reversed)."""
    from landlab_sph.surface.swe import PAIR_DATA, pair_table

    sph = dam_break(skin=0.25)
    sub_steps(sph, 5)
    st, lists = sph._store, sph._forces.lists
    g = sph._g
    data = pair_table(lists.row_of_slot, lists.flip_of_slot, lists.search[0], lists.volume, st["h"], st["vx"],
                      st["vy"], st["omega"], st["depth"], st["bx"], st["by"], g)
    c = lists.combined
    j2 = 1.0 + st["bx"] ** 2 + st["by"] ** 2
    h = c(st["h"])
    ref = {
        "x": lists.search[0][:, 0], "y": lists.search[0][:, 1], "vx": c(st["vx"], 1), "vy": c(st["vy"], 2),
        "volume": lists.volume, "h": h, "inv_h": 1.0 / h, "pterm": c(g / (2.0 * j2 * st["omega"] * st["h"] ** 4)),
        "cs": c(np.sqrt(g * st["depth"] / j2)), "depth": c(st["depth"]),
    }
    assert lists.gslots.size > 0 and np.any(lists.flip_of_slot == 3)  # ghosts, corner ones too
    for k, name in enumerate(PAIR_DATA):
        np.testing.assert_allclose(data[:, k], ref[name], rtol=1e-14, atol=0, err_msg=name)


def test_caps_give_thin_water_room_and_isolated_water_the_maximum():
    """The caps of new lists (SurfaceForces.caps): room for 8 passes of the last growth of h, at
    least 5 %; 1.5 h where h is over a third of h_max (thin water, whose h jumps when a neighbour
    moves off); h_max itself once 1.5 x the cap reaches it. Isolated particles (d h^2 constant:
    no consistent h) then go to h_max in their first pass and keep their lists after it."""
    grid = closed_box((40, 40), 1.0, (0.0, 0.0), lambda x, y: 0.0 * x)
    sph = ShallowWaterSPH(grid, mannings_n=0.02, particle_spacing=1.0)
    x, y = lattice(5.0, 35.0, 5.0, 35.0, 10.0)  # 9 particles 10 m apart
    sph.add_particles(x, y, 1e-3)
    forces = sph._forces
    h_max = forces._h_max
    st = sph._store
    h = np.array([0.1, 0.2, 0.3, 0.34, 0.44, 0.45, 0.67, 0.9, 1.0]) * h_max
    st["h_growth"] = [0.0, 0.02, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    expected = np.array([1.05 * h[0], 1.16 * h[1], 1.05 * h[2], 1.5 * h[3], 1.5 * h[4], h_max, h_max, h_max,
                         h_max])  # 1.5 x 1.5 x 0.45 > 1
    np.testing.assert_allclose(forces.caps(st, h), expected, rtol=1e-15)
    st["h_growth"] = 0.0
    sph.run_one_step(0.1)  # one sub-step: two force passes
    np.testing.assert_array_equal(st["h"], h_max)
    before = dict(forces.counts)
    sph.run_one_step(0.1)
    counts = {k: forces.counts[k] - before[k] for k in before}
    # a call's fresh pass (each call starts from one) and the sub-step's: one search, no rebuild at a cap
    assert counts == {"passes": 2, "particle_passes": 18, "searches": 1, "capped": 0}
