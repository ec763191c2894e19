"""The bicubic bed: exact on planes and quadrics, C1, consistent derivatives."""

import numpy as np
import pytest

from landlab_sph.surface.terrain import bicubic_coefficients, fill_solid, sample_bed

X0, Y0, DX, DY = -3.0, 2.0, 0.5, 0.8
NX, NY = 12, 9


def raster(f):
    x = X0 + DX * np.arange(NX)
    y = Y0 + DY * np.arange(NY)
    xx, yy = np.meshgrid(x, y)
    return f(xx, yy)


def points(n=500, seed=0):
    rng = np.random.default_rng(seed)
    return X0 + rng.random(n) * DX * (NX - 1), Y0 + rng.random(n) * DY * (NY - 1)


@pytest.mark.parametrize(
    "f, grad, hess",
    [
        (lambda x, y: 3.0 - 0.7 * x + 0.2 * y, lambda x, y: (-0.7 + 0 * x, 0.2 + 0 * x), (0.0, 0.0, 0.0)),
        (  # monotone in x and y over the raster: the limiter stays inactive
            lambda x, y: 0.1 * x**2 + 0.05 * x * y + 0.1 * y**2 + 2.0 * x + 3.0 * y,
            lambda x, y: (0.2 * x + 0.05 * y + 2.0, 0.05 * x + 0.2 * y + 3.0),
            (0.2, 0.05, 0.2),
        ),
        (  # vertex on a node (x = -1.5, y = 4.4)
            lambda x, y: 0.3 * (x + 1.5) ** 2 + 0.45 * (y - 4.4) ** 2,
            lambda x, y: (0.6 * (x + 1.5), 0.9 * (y - 4.4)),
            (0.6, 0.0, 0.9),
        ),
    ],
    ids=["plane", "quadric", "paraboloid"],
)
def test_planes_and_quadrics_are_exact(f, grad, hess):
    coef = bicubic_coefficients(raster(f), DX, DY)
    x, y = points()
    b, bx, by, bxx, bxy, byy = sample_bed(x, y, coef, X0, Y0, DX, DY)
    gx, gy = grad(x, y)
    np.testing.assert_allclose(b, f(x, y), atol=1e-12)
    np.testing.assert_allclose(bx, gx, atol=1e-11)
    np.testing.assert_allclose(by, gy, atol=1e-11)
    for got, want in zip((bxx, bxy, byy), hess):
        np.testing.assert_allclose(got, want, atol=1e-10)


def bumpy(x, y):
    return np.sin(1.3 * x) * np.cos(0.7 * y) + 0.1 * x * y


def test_nodal_values_are_interpolated():
    z = raster(bumpy)
    coef = bicubic_coefficients(z, DX, DY)
    xx, yy = np.meshgrid(X0 + DX * np.arange(NX), Y0 + DY * np.arange(NY))
    b = sample_bed(xx.ravel(), yy.ravel(), coef, X0, Y0, DX, DY)[0]
    np.testing.assert_allclose(b, z.ravel(), atol=1e-13)


def test_surface_is_c1_across_patch_edges():
    coef = bicubic_coefficients(raster(bumpy), DX, DY)
    eps = 1e-10
    y = Y0 + DY * np.linspace(0.1, NY - 1.1, 50)
    for i in range(1, NX - 1):  # vertical patch edges
        xe = np.full_like(y, X0 + i * DX)
        left = np.array(sample_bed(xe - eps, y, coef, X0, Y0, DX, DY)[:3])
        right = np.array(sample_bed(xe + eps, y, coef, X0, Y0, DX, DY)[:3])
        np.testing.assert_allclose(left, right, atol=1e-8)
    x = X0 + DX * np.linspace(0.1, NX - 1.1, 50)
    for j in range(1, NY - 1):  # horizontal patch edges
        ye = np.full_like(x, Y0 + j * DY)
        below = np.array(sample_bed(x, ye - eps, coef, X0, Y0, DX, DY)[:3])
        above = np.array(sample_bed(x, ye + eps, coef, X0, Y0, DX, DY)[:3])
        np.testing.assert_allclose(below, above, atol=1e-8)


def test_derivatives_are_derivatives_of_the_surface():
    coef = bicubic_coefficients(raster(bumpy), DX, DY)
    x, y = points(200, seed=4)
    h = 1e-6
    b, bx, by, bxx, bxy, byy = sample_bed(x, y, coef, X0, Y0, DX, DY)
    xp = sample_bed(x + h, y, coef, X0, Y0, DX, DY)
    xm = sample_bed(x - h, y, coef, X0, Y0, DX, DY)
    yp = sample_bed(x, y + h, coef, X0, Y0, DX, DY)
    ym = sample_bed(x, y - h, coef, X0, Y0, DX, DY)
    # skip points within h of a patch edge, where the Hessian may jump
    s = ((x - X0) / DX) % 1.0
    t = ((y - Y0) / DY) % 1.0
    ok = (np.minimum(s, 1 - s) > 1e-4) & (np.minimum(t, 1 - t) > 1e-4)
    np.testing.assert_allclose(((xp[0] - xm[0]) / (2 * h))[ok], bx[ok], atol=1e-7)
    np.testing.assert_allclose(((yp[0] - ym[0]) / (2 * h))[ok], by[ok], atol=1e-7)
    np.testing.assert_allclose(((xp[1] - xm[1]) / (2 * h))[ok], bxx[ok], atol=1e-6)
    np.testing.assert_allclose(((yp[1] - ym[1]) / (2 * h))[ok], bxy[ok], atol=1e-6)
    np.testing.assert_allclose(((yp[2] - ym[2]) / (2 * h))[ok], byy[ok], atol=1e-6)


def test_monotone_data_is_interpolated_at_fourth_order():
    """Where the limiter is inactive the bed is the C2 spline (O(d^4))."""
    errors = []
    for n in (10, 20, 40):
        x = np.linspace(0.0, 2.0, n + 1)
        xx, yy = np.meshgrid(x, x)
        d = x[1] - x[0]
        coef = bicubic_coefficients(np.exp(0.7 * xx + 0.4 * yy), d, d)
        px, py = np.random.default_rng(0).random((2, 400)) * 2.0
        b = sample_bed(px, py, coef, 0.0, 0.0, d, d)[0]
        errors.append(np.abs(b - np.exp(0.7 * px + 0.4 * py)).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders.min() > 3.5, orders


def test_error_at_extrema_is_bounded_by_the_limiter():
    """Near an extremum a clipped slope is off by at most d |f''|, so the value
    is off by at most d^2 |f''| / 4 (|f''| <= 1 for sin x cos y)."""
    for n in (10, 20, 40, 80):
        x = np.linspace(0.0, 2.0, n + 1)
        xx, yy = np.meshgrid(x, x)
        d = x[1] - x[0]
        coef = bicubic_coefficients(np.sin(xx) * np.cos(yy), d, d)
        px, py = np.random.default_rng(0).random((2, 2000)) * 2.0
        b = sample_bed(px, py, coef, 0.0, 0.0, d, d)[0]
        assert np.abs(b - np.sin(px) * np.cos(py)).max() <= 0.25 * d * d


@pytest.mark.parametrize("shape", [(3, 3), (4, 9), (7, 3), (20, 31)])
def test_node_slopes_are_scipys_not_a_knot_spline_limited(shape):
    """The compiled spline solve gives scipy's not-a-knot CubicSpline slopes at
    the nodes (then the limiter), to round-off, along both axes."""
    from scipy.interpolate import CubicSpline

    from landlab_sph.surface.terrain import _diff

    rng = np.random.default_rng(1)
    for z in (rng.random(shape), np.exp(0.3 * np.add.outer(np.arange(shape[0]), np.arange(shape[1])))):
        for axis, h in ((0, 0.8), (1, 0.5)):
            coords = h * np.arange(z.shape[axis])
            m = np.moveaxis(CubicSpline(coords, z, axis=axis, bc_type="not-a-knot")(coords, 1), axis, 0)
            sec = np.moveaxis(np.diff(z, axis=axis) / h, axis, 0)
            left, right = np.concatenate([sec[:1], sec]), np.concatenate([sec, sec[-1:]])
            m = np.where((left * right > 0.0) & (m * left <= 0.0), 0.0, m)
            m = np.sign(m) * np.minimum(np.abs(m), 3.0 * np.minimum(np.abs(left), np.abs(right)))
            np.testing.assert_allclose(_diff(z, h, axis), np.moveaxis(m, 0, axis), rtol=1e-12, atol=1e-12)


def test_bad_raster():
    with pytest.raises(ValueError, match="z"):
        bicubic_coefficients(np.zeros(5), 1.0, 1.0)


def test_fill_solid_keeps_planes_and_fills_everything():
    z = raster(lambda x, y: 2.0 - 0.3 * x + 0.1 * y)
    solid = np.zeros(z.shape, dtype=bool)
    solid[0, :] = solid[-1, :] = solid[:, 0] = solid[:, -1] = True
    solid[3:6, 4:8] = True  # an interior block
    noisy = np.where(solid, -9999.0, z)
    filled = fill_solid(noisy, solid)
    # the two rings next to the open nodes are the plane's values
    near = solid & ~np.pad(solid[1:-1, 1:-1] & solid[:-2, 1:-1] & solid[2:, 1:-1], 1, constant_values=False)
    np.testing.assert_allclose(filled[near], z[near], atol=1e-12)
    assert np.all(np.isfinite(filled))
    far = np.ones((9, 9), dtype=bool)
    far[4, 4] = False
    assert np.all(fill_solid(np.where(far, -9999.0, 5.0), far) == 5.0)


def test_no_overshoot_at_a_cliff():
    """A 10 m step: the bed stays between the plateau and the floor (no dam)."""
    x = np.arange(20.0)
    z = np.where(x < 10.0, 10.0, 0.0)[None, :] * np.ones((4, 1))
    coef = bicubic_coefficients(z, 1.0, 1.0)
    px = np.linspace(0.0, 19.0, 2000)
    b = sample_bed(px, np.full_like(px, 1.5), coef, 0.0, 0.0, 1.0, 1.0)[0]
    assert b.max() <= 10.0 + 1e-12 and b.min() >= -1e-12
    assert np.all(np.diff(b) <= 1e-12)  # monotone down the cliff


def test_curvature_bound_is_the_largest_hessian_norm_on_the_patch_lattices():
    """curvature_bound's separable evaluation against the Hessian of bed_at at every point of each
    patch's 5 x 5 lattice, maximised over the patch and its eight neighbours (brute force)."""
    from landlab_sph.surface.terrain import bed_at, curvature_bound

    rng = np.random.default_rng(5)
    z = raster(lambda x, y: np.sin(1.3 * x) * np.cos(0.9 * y) + 0.2 * x * y) + 0.05 * rng.random((NY, NX))
    coef = bicubic_coefficients(z, DX, DY)
    ny, nx = coef.shape[:2]
    own = np.zeros((ny, nx))
    for j in range(ny):
        for i in range(nx):
            for s in np.linspace(0.0, 1.0, 5):
                for t in np.linspace(0.0, 1.0, 5):
                    # a point inside patch (j, i); its edges from the inside (the Hessian jumps there)
                    x = X0 + DX * (i + np.clip(s, 1e-9, 1.0 - 1e-9))
                    y = Y0 + DY * (j + np.clip(t, 1e-9, 1.0 - 1e-9))
                    _, _, _, bxx, bxy, byy = bed_at(x, y, coef, X0, Y0, DX, DY)
                    own[j, i] = max(own[j, i], 0.5 * abs(bxx + byy) + np.sqrt(0.25 * (bxx - byy) ** 2 + bxy**2))
    expected = np.zeros_like(own)
    for j in range(ny):
        for i in range(nx):
            expected[j, i] = own[max(j - 1, 0):j + 2, max(i - 1, 0):i + 2].max()
    got = curvature_bound(coef, DX, DY)
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=0)  # the 1e-9 shift
    assert got.min() > 0.0
    plane = bicubic_coefficients(raster(lambda x, y: 1.0 + 0.3 * x - 0.2 * y), DX, DY)
    assert np.abs(curvature_bound(plane, DX, DY)).max() < 1e-12
