"""Particle splitting and merging (landlab_sph.surface.refine, ShallowWaterSPH's ``refinement``).

The split pattern is checked against a brute-force solve of the model's own
depth (consistent h, gather sums) in a square lattice; every split and merge
conserves volume, momentum and grain volume to round-off; a lake at rest
stays at rest through splits and merges; budgets close and restarts are exact.
"""

import copy

import numpy as np
import pytest

from landlab_sph.components import ShallowWaterSPH
from landlab_sph.engine.kernels import CUBIC, WENDLAND, kernel_w
from landlab_sph.engine.particles import ParticleStore
from landlab_sph.problems.setups import closed_box, lattice
from landlab_sph.surface.refine import (
    SPLIT_PATTERN,
    Refinement,
    merge_partners,
    refine_store,
    split_daughters,
    split_pattern,
)

ETA = 1.5


def wendland(r, h):
    q = r / h
    s = np.maximum(1.0 - 0.5 * q, 0.0)
    return 7.0 / (4.0 * np.pi) / h**2 * s**4 * (2.0 * q + 1.0)


def cubic(r, h):
    q = r / h
    f = np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, 0.25 * np.maximum(2.0 - q, 0.0) ** 3)
    return 10.0 / (7.0 * np.pi) / h**2 * f


KERNELS = {WENDLAND: wendland, CUBIC: cubic}


def test_reference_kernels_are_the_models():
    for kind, w in KERNELS.items():
        for r in (0.0, 0.3, 1.1, 1.9, 2.5):
            assert w(r, 0.7) == pytest.approx(kernel_w(kind, r, 0.7, 2), rel=1e-12)


def consistent_depths(x, y, vol, w, iterations=200):
    """Brute force: h = eta sqrt(V / d), d_i = sum_j V_j W(r_ij, h_i), by fixed point."""
    r = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    h = np.full(x.size, ETA)
    for _ in range(iterations):
        h = ETA * np.sqrt(vol / (vol[None, :] * w(r, h[:, None])).sum(axis=1))
    return (vol[None, :] * w(r, h[:, None])).sum(axis=1), h


def lattice_split_error(kind, eps, lam_c):
    """RMS depth error (volume-weighted, particles within 3 spacings) after
    splitting the centre particle of a 13 x 13 unit lattice of unit volumes."""
    w = KERNELS[kind]
    g = np.arange(13.0) - 6.0
    X, Y = (a.ravel() for a in np.meshgrid(g, g))
    V = np.ones(X.size)
    d0, h0 = consistent_depths(X, Y, V, w)
    c = X.size // 2
    angle = np.arange(6) * np.pi / 3.0
    x = np.concatenate([np.delete(X, c), [0.0], eps * h0[c] * np.cos(angle)])
    y = np.concatenate([np.delete(Y, c), [0.0], eps * h0[c] * np.sin(angle)])
    vol = np.concatenate([np.delete(V, c), [lam_c], np.full(6, (1.0 - lam_c) / 6.0)])
    d, h = consistent_depths(x, y, vol, w)
    ref = np.concatenate([np.delete(d0, c), np.full(7, d0[c])])
    near = np.hypot(x, y) <= 3.0
    error = np.sqrt(np.sum((vol * (d - ref) ** 2)[near]) / np.sum((vol * ref**2)[near]))
    return error, h[-7:] / h0[c]


@pytest.mark.parametrize("kind, measured", [(WENDLAND, 0.0035), (CUBIC, 0.0024)])
def test_split_pattern_minimises_the_depth_error_in_a_lattice(kind, measured):
    """The table of the split's depth error (RMS within 3 spacings, brute force):

    ============  =========  =======  ================================
    kernel        epsilon    lam_c    error
    ============  =========  =======  ================================
    Wendland C2   0.196      0.215    0.35 % (ours)
    Wendland C2   0.4        0.314    3.9 % (Vacondio et al.'s epsilon)
    cubic         0.183      0.185    0.24 % (ours)
    ============  =========  =======  ================================

    Our (epsilon, lambda_c) is a minimum: every step of 0.02 in either makes it worse."""
    eps, lam_c, alpha_c, alpha_v = SPLIT_PATTERN[kind]
    best, h_ratio = lattice_split_error(kind, eps, lam_c)
    assert best == pytest.approx(measured, abs=1e-4)
    for de, dl in ((0.02, 0), (-0.02, 0), (0, 0.02), (0, -0.02)):
        assert lattice_split_error(kind, eps + de, lam_c + dl)[0] > best
    # the first guesses of the daughters' h are the consistent ones after the split
    assert h_ratio[0] == pytest.approx(alpha_c, abs=0.01)
    assert np.allclose(h_ratio[1:], alpha_v, atol=0.01)
    if kind == WENDLAND:
        assert lattice_split_error(kind, 0.4, 0.314)[0] > 0.035


def test_vacondio_fractions_reproduced_by_their_functional():
    """Cross-check of the quadrature: Vacondio et al.'s (2012) functional,
    int [W(x, h) - sum_k lam_k W(x - x_k, alpha h)]^2 dA at epsilon = 0.4,
    alpha = 0.9, gives their centre fraction 0.1787 for the cubic spline.
    (Our h is re-solved after a split, so their alpha does not hold for us:
    hence the lattice fit above.)"""
    g = np.linspace(-2.6, 2.6, 521)
    X, Y = np.meshgrid(g, g)
    angle = np.arange(6) * np.pi / 3.0
    w0 = cubic(np.hypot(X, Y), 1.0)
    wc = cubic(np.hypot(X, Y), 0.9)
    ring = sum(cubic(np.hypot(X - 0.4 * np.cos(a), Y - 0.4 * np.sin(a)), 0.9) for a in angle)
    a, b = w0 - ring / 6.0, wc - ring / 6.0
    assert np.sum(a * b) / np.sum(b * b) == pytest.approx(0.1787, abs=2e-4)


def test_split_pattern_is_symmetric_and_sums_to_one():
    for kind in (WENDLAND, CUBIC):
        offsets, fractions, h_ratios = split_pattern(kind)
        assert fractions.sum() == pytest.approx(1.0, abs=1e-15)
        assert np.abs(fractions @ offsets).max() < 1e-15  # centre of volume at the parent
        assert np.allclose(np.hypot(*offsets[1:].T), SPLIT_PATTERN[kind][0])


def test_split_daughters_conserve_volume_and_sediment_and_shrink_near_walls():
    rng = np.random.default_rng(3)
    n = 200
    x, y = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    h, vol, sed = rng.uniform(0.1, 0.5, n), rng.uniform(1e-3, 1.0, n), rng.uniform(0, 1e-2, n)

    def is_open(px, py):  # a wall at y = 0.9
        return py < 0.9

    split, dx, dy, dvol, dsed = split_daughters(x, y, h, vol, sed, WENDLAND, is_open)
    assert np.all(np.abs(dvol.sum(axis=1) - vol[split]) <= 2 * np.spacing(vol[split]))
    assert np.all(np.abs(dsed.sum(axis=1) - sed[split]) <= 2 * np.spacing(sed[split]) + 1e-300)
    assert np.all(y[split, None] + dy < 0.9)
    eps = SPLIT_PATTERN[WENDLAND][0]
    radius = np.hypot(dx[:, 1], dy[:, 1]) / (eps * h[split])
    reach = np.sin(np.pi / 3.0) * eps  # the hexagon's highest vertex
    near = y[split] + reach * h[split] >= 0.9
    assert np.all(np.isin(np.round(radius, 12), (1.0, 0.5, 0.25)))
    assert np.all(radius[near] < 1.0) and np.all(radius[~near] == pytest.approx(1.0))
    # those that fit no hexagon stay
    stay = np.setdiff1d(np.arange(n), split)
    assert stay.size and np.all(y[stay] + 0.25 * reach * h[stay] >= 0.9)


def test_merge_partners_are_mutual_nearest_within_h():
    rng = np.random.default_rng(5)
    x, y = rng.uniform(0, 10, 400), rng.uniform(0, 10, 400)
    h = np.full(400, 0.3)
    cand = np.flatnonzero(rng.uniform(size=400) < 0.7)
    a, b = merge_partners(x, y, h, cand)
    # brute force
    p = np.column_stack([x[cand], y[cand]])
    dist = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(dist, np.inf)
    near = dist.argmin(axis=1)
    want = {(cand[i], cand[j]) for i, j in enumerate(near) if near[j] == i and i < j and dist[i, j] < 0.3}
    assert set(zip(a.tolist(), b.tolist())) == want and len(want) > 10


FIELDS = {k: np.float64 for k in ("x", "y", "vx", "vy", "volume", "h", "depth", "sediment")}
FIELDS["from_split"] = np.int8


def test_refine_store_conserves_volume_momentum_sediment_and_keeps_ids():
    rng = np.random.default_rng(11)
    n = 300
    store = ParticleStore(FIELDS)
    x, y = rng.uniform(0, 1, n), rng.uniform(0, 1, n)  # ~0.06 m apart: the deep ones have h ~0.05 m
    vol = rng.uniform(0.5, 2.0, n) * 0.01
    spacing = 0.1
    # r = d s^2 / V: a third thin (split), a third deep (merge), a third neither
    r = rng.choice([0.05, 1.0, 8.0], n)
    depth = r * vol / spacing**2
    store.add(x=x, y=y, vx=rng.normal(0, 0.05, n), vy=rng.normal(0, 0.05, n), volume=vol,
              h=ETA * np.sqrt(vol / depth), depth=depth, sediment=vol * rng.uniform(0, 0.1, n))
    before = {k: np.array(store[k]) for k in store.fields}
    ids_before = store.ids.copy()
    next_id = store.next_id
    params = Refinement()
    splits, merges = refine_store(store, params, spacing, 9.81, WENDLAND, lambda px, py: np.ones(px.shape, bool), 10.0)
    assert splits > 50 and merges > 5
    assert len(store) == n + 6 * splits - merges
    V, Vb = store["volume"], before["volume"]
    assert abs(V.sum() - Vb.sum()) <= 1e-15 * Vb.sum()
    for k in ("vx", "vy"):
        assert abs(np.sum(V * store[k]) - np.sum(Vb * before[k])) <= 1e-15 * np.sum(Vb * np.abs(before[k]))
    for k in ("x", "y"):  # centre of volume
        assert abs(np.sum(V * store[k]) - np.sum(Vb * before[k])) <= 1e-14 * np.sum(Vb * before[k])
    assert abs(store["sediment"].sum() - before["sediment"].sum()) <= 1e-15 * before["sediment"].sum()
    # untouched particles keep their ids and values; new ones get fresh ids
    kept = np.isin(store.ids, ids_before)
    assert kept.sum() == n - splits - 2 * merges
    assert np.all(store.ids[~kept] >= next_id)
    assert store["from_split"].sum() == 7 * splits
    pos = np.searchsorted(ids_before, store.ids[kept])
    assert np.array_equal(store["x"][kept], before["x"][pos])


def test_refinement_rejects_bad_values_by_name():
    with pytest.raises(ValueError, match="split_depth_ratio"):
        Refinement(split_depth_ratio=-1.0)
    with pytest.raises(ValueError, match="merge_depth_ratio"):
        Refinement(split_depth_ratio=0.5, merge_depth_ratio=2.0)  # fresh daughters would merge back
    with pytest.raises(ValueError, match="unknown key"):
        Refinement.from_keyword({"split_ratio": 0.5})
    with pytest.raises(ValueError, match="refinement"):
        Refinement.from_keyword("yes")
    assert Refinement.from_keyword(None) is None and Refinement.from_keyword(True) == Refinement()


PATCHWORK = {"split_depth_ratio": 0.5}
"""Splits the coarse third of :func:`patchwork_lake` (r = 1/4)."""


def patchwork_lake(refinement, depth=0.5, L=5.0, s=0.25):
    """A still lake over a bumpy bed in a closed box, seeded coarse (spacing
    2 s, r = 1/4: splits) on its left third, fine (s / 3, r = 9: merges) on its
    right third and on the lattice s between."""
    dx = 2 * s
    n = int(round(L / dx)) + 2

    def bed(x, y):
        return 0.05 * np.sin(3.0 * np.pi * x / L) * np.cos(2.0 * np.pi * y / L)

    grid = closed_box((n, n), dx, (-dx, -dx), bed)
    sph = ShallowWaterSPH(grid, mannings_n=0.0, refinement=refinement)
    lo, hi = -0.5 * dx, (n - 2.5) * dx
    third = (hi - lo) / 3.0
    for (a, b), spacing in (((lo, lo + third), 2 * s), ((lo + third, lo + 2 * third), s), ((lo + 2 * third, hi), s / 3)):
        x, y = lattice(a, b, lo, hi, spacing)
        sph.add_particles(x, y, (depth - bed(x, y)) * spacing**2, concentration=0.01)
    return sph


def test_merges_and_splits_close_the_budgets():
    """Two crossings of the patchwork lake: a third split, a third merged;
    water and sediment budgets close to round-off, no particle below the
    minimum volume (1 mm on the lattice)."""
    sph = patchwork_lake(PATCHWORK)
    for _ in range(2):
        sph.run_one_step(5.0 / np.sqrt(9.81 * 0.5))
    log = sph.refinement_log
    assert log["splits"] >= 25 and log["merges"] >= 500, log  # measured 30 and 690
    p = sph.particles
    assert int(p.from_split.values.sum()) > 0
    b = sph.water_budget
    assert abs(b["residual"]) <= 1e-12 * b["added"]
    sb = sph.sediment_budget
    assert abs(sb["residual"]) <= 1e-12 * sb["added"]
    assert p.volume.values.min() >= 1e-3 * 0.25**2


def split_lake(crossings, depth=0.5, L=5.0, s=0.25):
    """The lake of test_shallow_water_validation with every particle split once
    (split_depth_ratio 1.3 > its r = 1): (sph, kinetic energies per crossing)."""
    dx = 2 * s
    n = int(round(L / dx)) + 2

    def bed(x, y):
        return 0.05 * np.sin(3.0 * np.pi * x / L) * np.cos(2.0 * np.pi * y / L)

    grid = closed_box((n, n), dx, (-dx, -dx), bed)
    sph = ShallowWaterSPH(grid, mannings_n=0.0, refinement={"split_depth_ratio": 1.3, "merge_depth_ratio": None})
    x, y = lattice(-0.5 * dx, (n - 2.5) * dx, -0.5 * dx, (n - 2.5) * dx, s)
    sph.add_particles(x, y, (depth - bed(x, y)) * s * s)
    ke = []
    for _ in range(crossings):
        sph.run_one_step(L / np.sqrt(9.81 * depth))
        ke.append(sph.energy()[0])
    return sph, np.array(ke)


def test_split_lake_comes_to_rest():
    """Every particle of the lake split (400 splits, 2800 particles): the
    kinetic energy of the split's transient decays (measured 1.0e-2 after the
    first crossing, 3.5e-4 after the fifth, m^5/s^2) and the budget closes."""
    sph, ke = split_lake(5)
    assert sph.refinement_log == {"splits": 400, "merges": 0}
    assert ke[-1] < 0.05 * ke[0]
    assert ke[-1] < 1e-3 * sph.water_budget["stored"] * 9.81 * 0.5
    b = sph.water_budget
    assert abs(b["residual"]) <= 1e-12 * b["added"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured 1.21 % after 50 crossings (kinetic energy 3e-6 m^5/s^2, at rest): "
                   "the daughters' hexagons leave a disordered particle set whose depth sums scatter by ~1 %")
def test_split_lake_surface_within_half_a_percent():
    """The lake test's criterion (particle free-surface RMS within 0.5 % of the
    depth after 50 crossings) for the split lake."""
    sph, ke = split_lake(50)
    p = sph.particles
    assert (p.depth + p.z).values.std() / 0.5 < 5e-3


def test_refinement_restart_is_bitwise():
    sph = patchwork_lake(PATCHWORK)
    sph.run_one_step(0.5)
    assert sph.refinement_log["splits"] > 0
    import tempfile, os

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "state.nc")
        sph.save_state(path)
        # a grid of its own, as in a new process: two components on one grid share its
        # surface_water__depth, and each would take the other's writes for another's changes
        other = ShallowWaterSPH.from_state(copy.deepcopy(sph.grid), path)
    assert other.refinement_log == sph.refinement_log
    sph.run_one_step(0.5)
    other.run_one_step(0.5)
    assert other.refinement_log == sph.refinement_log
    for name in ("x", "y", "u", "v", "volume", "from_split"):
        assert np.array_equal(sph.particles[name].values, other.particles[name].values), name
    assert np.array_equal(sph.particles.id.values, other.particles.id.values)
