"""Mirror images at walls: in a closed box, a channel narrower than the kernel
support and its corners, the images make every particle's kernel sum that of
the infinite lattice, which a brute-force sum gives."""

import numpy as np
import pytest

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.engine.kernels import wendland_w
from landlab_sph.problems.setups import closed_box, lattice


def infinite_lattice_depth(depth, spacing, eta, reach=12):
    """Depth at a particle of an unbounded square lattice of columns of ``depth``
    [m], with h = eta sqrt(V / d) solved to consistency by fixed point."""
    i = np.arange(-reach, reach + 1)
    r = spacing * np.hypot(*np.meshgrid(i, i)).ravel()
    volume = depth * spacing**2
    d = depth
    for _ in range(200):
        h = eta * np.sqrt(volume / d)
        d = volume * sum(wendland_w(q, h, 2) for q in r)
    return d


@pytest.mark.parametrize(
    "rows, per_cell, eta, excess", [(3, 1, 1.5, 0.00518), (3, 2, 2.0, 0.00121), (4, 1, 2.0, 0.00121)]
)
def test_narrow_channels_see_the_infinite_lattice(rows, per_cell, eta, excess):
    """Still water in a closed channel one or two cells wide, 1 or 2 particles
    across, narrower than the kernel support (2 eta spacings from a particle):
    with images of images across both walls, and their products at the
    corners, every particle's depth is the infinite lattice's (``excess``
    over the lattice's volume per area), and nothing moves. With one image
    per wall the sums are up to 4.5 % short."""
    dx, depth = 1.0, 0.5
    s = dx / per_cell
    grid = closed_box((rows, 12), dx, (0.0, 0.0), lambda x, y: 0.0 * x)
    sph = ShallowWaterSPH(grid, particle_spacing=s, mannings_n=0.0, smoothing_factor=eta)
    x, y = lattice(0.5 * dx, 10.5 * dx, 0.5 * dx, (rows - 1.5) * dx, s)
    sph.add_particles(x, y, depth * s * s)
    sph.run_one_step(0.5)
    st = sph._store
    expected = infinite_lattice_depth(depth, s, eta)
    assert expected / depth - 1.0 == pytest.approx(excess, abs=1e-5)
    np.testing.assert_allclose(st["depth"], expected, rtol=1e-9)
    assert np.max(np.hypot(st["vx"], st["vy"])) < 1e-9


def test_the_clearance_shortcut_gives_the_same_ghosts_as_the_full_search():
    """mirror_ghosts skips particles whose node is farther from every wall than
    their radius (wall_clearance); a clearance of 0 everywhere makes it search
    the faces of every particle. Random interior walls, radii up to 3 cells."""
    from landlab_sph.engine.nodes import WALL
    from landlab_sph.surface.walls import mirror_ghosts, wall_clearance

    rng = np.random.default_rng(3)
    kind = np.zeros((30, 40), dtype=np.int8)
    kind[rng.random(kind.shape) < 0.03] = WALL
    kind[0], kind[-1], kind[:, 0], kind[:, -1] = WALL, WALL, WALL, WALL
    x, y = rng.uniform(0.5, 38.5, 3000), rng.uniform(0.5, 28.5, 3000)
    radius = 3.0 * rng.random(3000) ** 2
    clear = wall_clearance(kind)
    assert clear.max() > 2  # the shortcut is taken somewhere
    fast = mirror_ghosts(x, y, radius, kind, 0.0, 0.0, 1.0, 1.0, clear)
    full = mirror_ghosts(x, y, radius, kind, 0.0, 0.0, 1.0, 1.0, np.zeros_like(clear))
    assert fast[0].size > 100
    for a, b in zip(fast, full):
        np.testing.assert_array_equal(a, b)


def test_ghost_pairs_are_mutual_at_a_convex_wall_corner():
    """A ghost T(q) of particle q is in the sums of particle p only if the ghost
    T^-1(p) of p is in q's: the pair p-T(q) and q-T^-1(p) are then one
    interaction (same distance, same mirror axes), whose forces have their
    reaction. One CLOSED node inside a flat box: particles beside the end of
    its faces have no image across them, and (unfiltered) saw the images of
    those that have, which did work (E/E0 1.47 in 3 s)."""
    from landlab_sph.engine.kernels import SUPPORT

    grid = closed_box((7, 12), 1.0, (0.0, 0.0), lambda x, y: 0.0 * x)
    grid.status_at_node[4 * 12 + 6] = grid.BC_NODE_IS_CLOSED
    sph = ShallowWaterSPH(grid, mannings_n=0.0, particle_spacing=0.5, artificial_viscosity=0.0)
    x, y = lattice(3.75, 8.25, 2.75, 3.25, 0.5)
    sph.add_particles(x, y, 0.2 * 0.25)
    sph.run_one_step(0.3)
    sph.calc_time_step()  # a force pass at the current positions
    lists, h = sph._forces.lists, sph._store["h"]
    first, count, nbr = lists.pairs
    spos, src, flip = lists.search[0], lists.row_of_slot, lists.flip_of_slot
    ghost = np.ones(spos.shape[0], dtype=bool)
    ghost[lists.slots] = False
    pairs = {}
    for p in range(first.size):
        for s in nbr[first[p]:first[p] + count[p]]:
            if not ghost[s] or src[s] == p:
                continue
            r = float(np.hypot(*(spos[lists.slots[p]] - spos[s])))
            if r < SUPPORT * max(h[p], h[src[s]]):
                pairs.setdefault((p, int(src[s]), int(flip[s])), []).append(r)
    assert any(f == 2 for _, _, f in pairs)  # images across the closed node's lower face
    for (p, q, f), rs in pairs.items():
        back = pairs.get((q, p, f), [])
        for r in rs:
            assert any(abs(r - b) <= 1e-12 for b in back), f"pair {p}-ghost({q}) (flip {f}) has no reaction"
