"""Pair lists kept over several sub-steps (landlab_sph.swe_pairs) against a
brute-force search at the current positions, and against rebuilding every step."""

import numpy as np
import pytest

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.kernels import SUPPORT
from landlab_sph.setups import closed_box, lattice
from landlab_sph.walls import mirror_ghosts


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


def listed_pairs(sph):
    """Per real particle: the set of (source particle, flip) it is paired with
    within the support max(2 h_i, 2 h_j), from the kept lists."""
    lists, st = sph._lists, sph._store
    first, count, nbr = lists.pairs
    spos = lists.search[0]
    source = lists.row_of_slot  # row of each sorted entry (the source of a ghost)
    flip = lists.flip_of_slot.astype(np.int64)
    alive = lists.volume > 0.0  # entries of particles that left have no volume
    h = st["h"]
    out = []
    for k in range(len(st)):
        j = nbr[first[k] : first[k] + count[k]]
        r = np.hypot(spos[lists.slots[k], 0] - spos[j, 0], spos[lists.slots[k], 1] - spos[j, 1])
        inside = (r < SUPPORT * np.maximum(h[k], h[source[j]])) & alive[j]
        out.append({(int(s), int(f)) for s, f in zip(source[j][inside], flip[j][inside])})
    return out


def brute_pairs(sph):
    """The same sets from the current positions and a fresh set of ghosts
    (mirrors across the faces within 2 h of each particle)."""
    st = sph._store
    x, y, h = st["x"], st["y"], st["h"]
    gx, gy, gsrc, gflip = mirror_ghosts(x, y, SUPPORT * h, *sph._walls)
    px, py = np.concatenate([x, gx]), np.concatenate([y, gy])
    source = np.concatenate([np.arange(x.size), gsrc])
    flip = np.concatenate([np.zeros(x.size, dtype=np.int64), gflip])
    r = np.hypot(x[:, None] - px[None], y[:, None] - py[None])
    inside = r < SUPPORT * np.maximum(h[:, None], h[source][None])
    return [{(int(s), int(f)) for s, f in zip(source[row], flip[row])} for row in inside]


@pytest.mark.parametrize("outlet", [False, True], ids=["closed", "outlet"])
def test_kept_lists_hold_every_pair_of_the_current_positions(outlet):
    sph = dam_break(skin=0.2, outlet=outlet)
    builds = []
    for _ in range(4):
        sub_steps(sph, 1)  # one sub-step per call: a fresh build, then...
        sub_steps(sph, 25)  # ...25 sub-steps in one call, the lists kept while valid
        builds.append(sph._lists)
        got, ref = listed_pairs(sph), brute_pairs(sph)
        missing = [k for k in range(len(ref)) if not ref[k] <= got[k]]
        assert not missing, f"pairs missing from the kept lists of {len(missing)} particles"
    # the check above is only worth something if lists were actually kept: the
    # positions at the last build differ from the current ones
    lists = sph._lists
    moved = np.hypot(sph._store["x"] - lists._x0, sph._store["y"] - lists._y0)
    assert moved.max() > 0.0
    if outlet:  # particles left while the lists were kept
        assert sph.water_budget["removed"] > 0.0 and lists.slots.size < lists.n_sorted - lists.gslots.size


@pytest.mark.parametrize("outlet", [False, True], ids=["closed", "outlet"])
def test_results_do_not_depend_on_the_skin_beyond_round_off(outlet):
    """A dam break against two walls and a concave corner on a bumpy bed: the
    trajectories with kept lists and with lists rebuilt every sub-step agree to
    round-off. With an outlet, particles leave while the lists are kept; the
    thin water left near the walls then has supports that reach mirror images
    the skinned build made (faces between R and (1 + s) R of their source) and a
    build without skin lacks, so there the agreement is to 1e-4 of the particle
    spacing (measured: 4e-6 m after 60 sub-steps) and the same particles leave."""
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
        atol = (1e-4 * 0.25 / 5.0 if outlet else 1e-11) * scale  # positions up to 5 m
        np.testing.assert_allclose(b._store[name][ob], a._store[name][oa], rtol=0, atol=atol, err_msg=name)
    ba, bb = a.water_budget, b.water_budget
    for key in ba:
        assert bb[key] == pytest.approx(ba[key], rel=1e-12, abs=1e-12 * ba["added"]), key
    assert (ba["removed"] > 0.0) == outlet


@pytest.mark.parametrize("skin", [-0.1, np.nan, np.inf])
def test_a_bad_skin_is_refused(skin):
    grid = closed_box((6, 6), 1.0, (0.0, 0.0), lambda x, y: 0.0 * x)
    with pytest.raises(ValueError, match="neighbour_skin"):
        ShallowWaterSPH(grid, neighbour_skin=skin)


def test_pair_table_matches_its_definition():
    """The fused table of pair_forces' columns against the columns built one by
    one from the per-particle arrays (ghosts take their source's values, with
    the mirrored velocity components reversed)."""
    from landlab_sph.swe import PAIR_DATA, pair_table

    sph = dam_break(skin=0.25)
    sub_steps(sph, 5)
    st, lists = sph._store, sph._lists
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
