"""Cell-linked-list neighbour search against numpy brute force."""
import itertools

import numpy as np
import pytest

from psph.kernels.neighbours import build_neighbour_list, build_neighbour_list_nb, cell_grid


def brute(x, n_query, n_total, radius):
    """Rows of j != i with |x_i - x_j| < radius, evaluated with the same
    float64 expression as the search: sum over axes, in order, of dx*dx."""
    x = np.asarray(x, float)
    xs = x[:n_total]
    r2 = radius * radius
    rows = []
    with np.errstate(over="ignore"):
        for i in range(n_query):
            dx = x[i] - xs
            d2 = dx[:, 0] * dx[:, 0]
            for a in range(1, x.shape[1]):
                d2 = d2 + dx[:, a] * dx[:, a]
            j = np.nonzero(d2 < r2)[0]
            rows.append(j[j != i])
    return rows


def check_csr(offsets, nbr, n_query, n_total):
    assert offsets.dtype == np.int64
    assert nbr.dtype == np.int32
    assert offsets.shape == (n_query + 1,)
    assert offsets[0] == 0 and offsets[-1] == len(nbr)
    assert np.all(np.diff(offsets) >= 0)
    for i in range(n_query):
        row = nbr[offsets[i]:offsets[i + 1]]
        assert np.all(np.diff(row) > 0), "row not strictly ascending"
        assert np.all((row >= 0) & (row < n_total))
        assert i not in row


def assert_matches_brute(x, n_query, n_total, radius):
    offsets, nbr = build_neighbour_list(x, n_query, n_total, radius)
    check_csr(offsets, nbr, n_query, n_total)
    rows = brute(x, n_query, n_total, radius)
    np.testing.assert_array_equal(np.diff(offsets), [len(r) for r in rows])
    if rows:
        np.testing.assert_array_equal(nbr, np.concatenate(rows).astype(np.int32))
    return offsets, nbr


@pytest.mark.parametrize("dim,n,mean_nbrs", [(1, 800, 10), (2, 3000, 30), (3, 3000, 40)])
def test_random_points(dim, n, mean_nbrs):
    rng = np.random.default_rng(10 + dim)
    x = rng.random((n, dim))
    unit_ball = {1: 2.0, 2: np.pi, 3: 4 * np.pi / 3}[dim]
    radius = (mean_nbrs / (n * unit_ball)) ** (1.0 / dim)
    off, _ = assert_matches_brute(x, n, n, radius)
    assert off[-1] > 0.5 * mean_nbrs * n


def test_clustered_points():
    rng = np.random.default_rng(3)
    x = np.vstack([rng.normal(0, 0.05, (1500, 3)), rng.normal(1, 0.3, (1000, 3))])
    assert_matches_brute(x, len(x), len(x), 0.04)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_lattice_exact_spacing(dim):
    m = {1: 60, 2: 20, 3: 9}[dim]
    g = np.array(list(itertools.product(range(m), repeat=dim)), float)
    n = len(g)
    # integer lattice: distances are exact, the strict '<' excludes spacing 1
    off, _ = assert_matches_brute(g, n, n, 1.0)
    assert off[-1] == 0
    off, _ = assert_matches_brute(g, n, n, np.nextafter(1.0, 2.0))
    assert off[-1] == 2 * dim * (m - 1) * m ** (dim - 1)
    assert_matches_brute(g, n, n, np.sqrt(2.0))
    assert_matches_brute(g, n, n, 2.0)
    # spacing 0.1 (not representable) with radius = spacing: many ties at
    # the rounding level and points on cell boundaries; same rule as brute force
    for dxl in (0.1, 0.3):
        x = g * dxl
        assert_matches_brute(x, n, n, dxl)
        assert_matches_brute(x, n, n, 1.5 * dxl)
    # shifted far from the origin (large coordinates, coarse rounding)
    assert_matches_brute(g * 0.1 + 1e6, n, n, 0.1)


def test_sparse_far_apart_points():
    rng = np.random.default_rng(4)
    clusters = [rng.random((300, 3)) * 0.2 + c for c in
                ([0, 0, 0], [1e6, 0, 0], [-3e7, 5e5, 1e9], [2.5, 2.5, 2.5])]
    lone = np.array([[1e12, -1e12, 0.0], [-1e11, 7.0, 3e10], [0.01, 0.0, 0.0]])
    x = np.vstack(clusters + [lone])
    n = len(x)
    lo, edge, nc = cell_grid(x, n, 0.05)
    assert edge >= 0.05
    assert np.prod(nc) <= 4 * n + 64
    assert_matches_brute(x, n, n, 0.05)
    # two points at huge separation, 1D and 2D
    assert_matches_brute(np.array([[0.0], [1e15], [0.5]]), 3, 3, 1.0)
    x2 = np.array([[0.0, 0.0], [1e300, -1e300], [1e-3, 1e-3]])
    assert_matches_brute(x2, 3, 3, 0.1)


def test_ghost_tail_and_unused_rows():
    rng = np.random.default_rng(5)
    n_total, n_query = 2000, 1300
    x = np.empty((n_total + 50, 3))
    x[:n_total] = rng.random((n_total, 3))
    x[n_total:] = np.nan  # rows beyond n_total must never be read
    off, nbr = assert_matches_brute(x, n_query, n_total, 0.1)
    assert np.any(nbr >= n_query)  # ghosts appear as neighbours
    assert len(off) == n_query + 1


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_images_as_ghosts(dim):
    rng = np.random.default_rng(20 + dim)
    L = np.array([1.0, 0.8, 1.3][:dim])
    n_real = {1: 300, 2: 1500, 3: 1500}[dim]
    radius = {1: 0.02, 2: 0.06, 3: 0.15}[dim]
    xr = rng.random((n_real, dim)) * L
    # images of the points near the faces (corners and edges included),
    # appended after the real points the way the ghost provider does it
    ghosts, origin = [], []
    for s in itertools.product((-1, 0, 1), repeat=dim):
        if not any(s):
            continue
        img = xr + np.array(s) * L
        keep = np.all((img >= -radius) & (img < L + radius), axis=1)
        ghosts.append(img[keep])
        origin.append(np.nonzero(keep)[0])
    x = np.ascontiguousarray(np.vstack([xr] + ghosts))
    origin = np.concatenate([np.arange(n_real)] + origin)
    off, nbr = build_neighbour_list(x, n_real, len(x), radius)
    check_csr(off, nbr, n_real, len(x))
    # reference: minimum-image brute force on the real points
    found_across = 0
    for i in range(n_real):
        d = xr[i] - xr
        d -= L * np.round(d / L)
        ref = np.nonzero(np.sum(d * d, axis=1) < radius * radius)[0]
        ref = ref[ref != i]
        row = nbr[off[i]:off[i + 1]]
        mapped = origin[row]
        assert len(np.unique(mapped)) == len(mapped), "a periodic pair found twice"
        np.testing.assert_array_equal(np.sort(mapped), ref)
        found_across += np.count_nonzero(row >= n_real)
    assert found_across > 0


def test_permutation_invariance_and_determinism():
    rng = np.random.default_rng(6)
    n = 2500
    x = rng.random((n, 3))
    radius = 0.09
    off, nbr = build_neighbour_list(x, n, n, radius)
    off_b, nbr_b = build_neighbour_list(x.copy(), n, n, radius)
    assert np.array_equal(off, off_b) and np.array_equal(nbr, nbr_b)  # run to run
    perm = rng.permutation(n)
    off_p, nbr_p = build_neighbour_list(np.ascontiguousarray(x[perm]), n, n, radius)
    # row a of the permuted list belongs to original point perm[a]
    for a in range(n):
        row_p = perm[nbr_p[off_p[a]:off_p[a + 1]]]
        i = perm[a]
        np.testing.assert_array_equal(np.sort(row_p), nbr[off[i]:off[i + 1]])
    assert off_p[-1] == off[-1]


def test_edge_cases():
    x = np.random.default_rng(7).random((10, 2))
    off, nbr = build_neighbour_list(x, 0, 10, 0.5)
    assert off.tolist() == [0] and len(nbr) == 0
    off, nbr = build_neighbour_list(np.zeros((0, 3)), 0, 0, 0.5)
    assert off.tolist() == [0] and len(nbr) == 0
    off, nbr = build_neighbour_list(x, 10, 10, 0.0)
    assert np.all(off == 0) and len(nbr) == 0
    off, nbr = build_neighbour_list(x[:1], 1, 1, 1.0)
    assert off.tolist() == [0, 0]
    # all points coincide: zero-size bounding box, every other point is a neighbour
    same = np.ones((7, 3)) * 0.3
    off, nbr = assert_matches_brute(same, 7, 7, 1e-3)
    assert np.all(np.diff(off) == 6)
    # infinite radius: everything
    off, nbr = build_neighbour_list(x, 10, 10, np.inf)
    assert np.all(np.diff(off) == 9)
    # non-contiguous / non-float64 input is accepted (converted)
    xf = np.asfortranarray(x.astype(np.float32))
    assert_matches_brute(xf.astype(np.float64), 10, 10, 0.4)
    off2, nbr2 = build_neighbour_list(np.asfortranarray(x), 10, 10, 0.4)
    off1, nbr1 = build_neighbour_list(x, 10, 10, 0.4)
    assert np.array_equal(off1, off2) and np.array_equal(nbr1, nbr2)


def test_bad_input():
    x = np.random.default_rng(8).random((10, 2))
    with pytest.raises(ValueError):
        build_neighbour_list(x, 11, 10, 0.1)
    with pytest.raises(ValueError):
        build_neighbour_list(x, 5, 11, 0.1)
    with pytest.raises(ValueError):
        build_neighbour_list(np.zeros((5, 4)), 5, 5, 0.1)
    with pytest.raises(ValueError):
        build_neighbour_list(np.zeros(5), 5, 5, 0.1)
    bad = x.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        build_neighbour_list(bad, 10, 10, 0.1)


def test_int64_index_variant():
    rng = np.random.default_rng(9)
    x = rng.random((500, 2))
    off32, nbr32 = build_neighbour_list(x, 400, 500, 0.1)
    off64, nbr64 = build_neighbour_list_nb(x, 400, 500, 0.1, np.int64)
    assert nbr64.dtype == np.int64
    assert np.array_equal(off32, off64) and np.array_equal(nbr32, nbr64)
