"""Pixel coverage, painter's-order layer weights and optics blur of ``flickervideo.optics``.

Where the expected values come from (none of them calls the package's rasterisers):

- Rect values are worked out by hand: pixel (r, c) is [c, c + 1) x [r, r + 1), so the coverage
  is (overlap with the column interval) x (overlap with the row interval).
- Exact per-pixel references written here: :func:`_clip_area` clips the polygon to the pixel
  square (Sutherland-Hodgman against the four half-planes) and takes the shoelace area of what
  is left; :func:`_disc_area` integrates the disc's vertical chord inside the square with
  ``scipy.integrate.quad`` (break points at the kinks, tolerance 1e-14 absolute). Both are exact
  up to rounding, so the package's float32 masks must match them to float32 rounding (``F32``).
- Brute force: :func:`_supersample` tests 64 x 64 points per pixel (cell midpoints) with
  ``matplotlib.path.Path.contains_points`` (polygons) or the distance to the centre (discs). A
  boundary of length <= sqrt(2) across a pixel passes through at most about 2 x 64 sqrt(2) = 181
  of its 1/64 px sample cells; only those can be misclassified, each by less than one cell
  (1/4096 px^2) with a varying sign (variance 1/12 cell^2 each), so the per-pixel error spreads
  by about sqrt(181 / 12) / 4096 = 1e-3. ``SS_TOL`` = 5e-3 is five of those; a wrong formula
  errs by 0.05 or more.
- Areas: the shoelace area (``Polygon.area``, checked against fan triangles in test_geometry),
  pi r^2, and the clipped references above for shapes partly outside the canvas.
- Blur: ``scipy.ndimage.gaussian_filter`` with ``radius = ceil(4 sigma)`` (a normalised, truncated
  Gaussian, zeros outside the padded canvas for the shapes, edge replication for the
  background) applied to the exact coverage on the padded canvas, as the module docstring
  specifies.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path
from scipy import integrate, ndimage

from flickervideo.errors import ParameterError
from flickervideo.geometry import Circle, Polygon, Rect
from flickervideo.optics import Layers, MaskPatch, layer_weights, shape_coverage
from flickervideo.optics.coverage import _coverage

F32 = 2.0**-24 * 2  # float32 rounding of values in [0, 1] (half an ulp at 1, with margin)
SS_TOL = 5e-3  # sampling error of 64 x 64 points per pixel, see the module docstring
SS_N = 64


# ---------------------------------------------------------------------------------------------
# independent references


def _clip_area(verts, x0, y0, x1, y1):
    """Area of polygon ∩ [x0, x1] x [y0, y1]: Sutherland-Hodgman clip, then shoelace."""
    poly = [(float(x), float(y)) for x, y in verts]

    def clip(poly, inside, cross):
        out = []
        for i in range(len(poly)):
            p, q = poly[i - 1], poly[i]
            if inside(q):
                if not inside(p):
                    out.append(cross(p, q))
                out.append(q)
            elif inside(p):
                out.append(cross(p, q))
        return out

    def at_x(k):
        return lambda p, q: (k, p[1] + (q[1] - p[1]) * (k - p[0]) / (q[0] - p[0]))

    def at_y(k):
        return lambda p, q: (p[0] + (q[0] - p[0]) * (k - p[1]) / (q[1] - p[1]), k)

    for inside, cross in (
        (lambda p: p[0] >= x0, at_x(x0)),
        (lambda p: p[0] <= x1, at_x(x1)),
        (lambda p: p[1] >= y0, at_y(y0)),
        (lambda p: p[1] <= y1, at_y(y1)),
    ):
        poly = clip(poly, inside, cross)
        if not poly:
            return 0.0
    s = sum(poly[i - 1][0] * poly[i][1] - poly[i][0] * poly[i - 1][1] for i in range(len(poly)))
    return abs(0.5 * s)


def _disc_area(cx, cy, r, x0, y0, x1, y1):
    """Area of disc ∩ [x0, x1] x [y0, y1] by quadrature of the clipped vertical chord.

    With x = cx + r sin(phi) the chord half-length is r cos(phi), so the integrand
    chord(phi) r cos(phi) has no square-root end singularity; its kinks (where the chord ends
    cross y0 or y1) are passed to quad as break points.
    """
    lo = math.asin(max(-1.0, min(1.0, (x0 - cx) / r)))
    hi = math.asin(max(-1.0, min(1.0, (x1 - cx) / r)))
    if hi <= lo:
        return 0.0

    def f(phi):
        s = r * math.cos(phi)
        return max(0.0, min(cy + s, y1) - max(cy - s, y0)) * r * math.cos(phi)

    kinks = [0.0]
    for yk in (y0, y1):
        if abs(yk - cy) < r:
            a = math.acos(abs(yk - cy) / r)
            kinks += [-a, a]
    kinks = sorted(k for k in kinks if lo < k < hi)
    val, _ = integrate.quad(f, lo, hi, points=kinks or None, epsabs=1e-14, epsrel=1e-12, limit=200)
    return val


def _reference(shape, r0, r1, c0, c1):
    """Exact coverage of pixels rows r0..r1, cols c0..c1 from the references above."""
    out = np.zeros((r1 - r0, c1 - c0))
    for i, r in enumerate(range(r0, r1)):
        for j, c in enumerate(range(c0, c1)):
            if isinstance(shape, Circle):
                out[i, j] = _disc_area(
                    shape.center_x, shape.center_y, shape.radius, c, r, c + 1, r + 1
                )
            else:
                out[i, j] = _clip_area(shape.vertices, c, r, c + 1, r + 1)
    return out


def _supersample(shape, r0, r1, c0, c1, n=SS_N):
    """Fraction of n x n cell midpoints per pixel inside the shape (a disc: distance test)."""
    off = (np.arange(n) + 0.5) / n
    ys = (np.arange(r0, r1)[:, None] + off).ravel()
    xs = (np.arange(c0, c1)[:, None] + off).ravel()
    gx, gy = np.meshgrid(xs, ys)
    if isinstance(shape, Circle):
        inside = (gx - shape.center_x) ** 2 + (gy - shape.center_y) ** 2 < shape.radius**2
    else:
        inside = Path(np.asarray(shape.vertices)).contains_points(np.c_[gx.ravel(), gy.ravel()])
    return inside.reshape(r1 - r0, n, c1 - c0, n).mean(axis=(1, 3))


def _on_canvas(patch, height, width, pad):
    """A patch of shape_coverage pasted on the padded canvas (h + 2 pad, w + 2 pad)."""
    out = np.zeros((height + 2 * pad, width + 2 * pad))
    out[
        patch.row0 + pad : patch.row0 + pad + patch.shape[0],
        patch.col0 + pad : patch.col0 + pad + patch.shape[1],
    ] = patch.data
    return out


def _star(cx, cy, radii, jitter):
    n = len(radii)
    theta = [2 * math.pi * (i + j) / n for i, j in enumerate(jitter)]
    return Polygon(
        vertices=[
            (cx + r * math.cos(t), cy + r * math.sin(t)) for t, r in zip(theta, radii, strict=True)
        ]
    )


def _total(layers):
    tot = layers.background.astype(np.float64)
    for p in layers.patches:
        if not p.empty:
            tot[p.slices] += p.data
    return tot


POLYGONS = {
    "triangle": Polygon(vertices=[(1.2, 1.1), (8.7, 2.3), (5.5, 9.9)]),
    "triangle_cw": Polygon(vertices=[(1.2, 1.1), (5.5, 9.9), (8.7, 2.3)]),
    # vertices on the pixel lattice, vertical and horizontal edges on grid lines
    "ell_integer": Polygon(vertices=[(1, 1), (7, 1), (7, 3), (3, 3), (3, 8), (1, 8)]),
    "arrow_concave": Polygon(
        vertices=[(0.3, 4.4), (6.1, 0.7), (4.6, 3.9), (9.8, 4.6), (4.4, 5.2), (6.6, 9.1)]
    ),
    "star": _star(
        6.3, 5.7, [5.1, 2.0, 4.7, 1.6, 5.3, 2.2, 4.9, 1.3], [0.1, 0.3, 0.0, 0.6, 0.2, 0.5, 0.4, 0.1]
    ),
    "thin_sliver": Polygon(vertices=[(0.5, 0.5), (11.3, 1.1), (0.6, 0.9)]),
}
CIRCLES = {
    "in_one_pixel": Circle(center_x=3.5, center_y=2.5, radius=0.3),
    "on_lattice_point": Circle(center_x=4, center_y=4, radius=0.5),
    "integer": Circle(center_x=5, center_y=5, radius=3),
    "general": Circle(center_x=7.3, center_y=6.45, radius=5.7),
    "tiny": Circle(center_x=2.01, center_y=1.99, radius=1e-3),
}


# ---------------------------------------------------------------------------------------------
# Rect


def test_rect_fractional_by_hand():
    # rows: [0.25, 1.25] overlaps row 0 by 0.75 and row 1 by 0.25;
    # cols: [0.5, 2.5] overlaps col 0 by 0.5, col 1 by 1, col 2 by 0.5
    p = shape_coverage(Rect(x=0.5, y=0.25, width=2, height=1), height=4, width=4)
    assert (p.row0, p.col0, p.shape) == (0, 0, (2, 3))
    expected = np.outer([0.75, 0.25], [0.5, 1.0, 0.5])
    np.testing.assert_array_equal(p.data, expected.astype(np.float32))
    assert p.data.dtype == np.float32


def test_integer_rect_is_exact_roi():
    # docs/design.md, "Conventions": an ROI x, y, width, height is frame[y:y+height, x:x+width]
    x, y, w, h = 3, 2, 5, 4
    full = shape_coverage(Rect(x=x, y=y, width=w, height=h), height=10, width=12).to_full(10, 12)
    expected = np.zeros((10, 12), np.float32)
    expected[y : y + h, x : x + w] = 1
    np.testing.assert_array_equal(full, expected)


def test_rect_clipped_and_padded():
    rect = Rect(x=-1.5, y=2, width=3, height=1)  # columns [-1.5, 1.5]
    p = shape_coverage(rect, height=4, width=4)
    assert (p.row0, p.col0) == (2, 0)
    np.testing.assert_array_equal(p.data, [[1.0, 0.5]])
    q = shape_coverage(rect, height=4, width=4, pad=2)
    assert (q.row0, q.col0) == (2, -2)
    np.testing.assert_array_equal(q.data, [[0.5, 1.0, 1.0, 0.5]])


@pytest.mark.parametrize(
    "shape",
    [
        Rect(x=-3, y=1, width=2.5, height=2),
        Rect(x=1, y=10, width=2, height=2),
        Circle(center_x=-2, center_y=3, radius=1.5),
        Polygon(vertices=[(12, 0), (14, 1), (12.5, 3)]),
    ],
)
def test_wholly_outside_is_empty(shape):
    p = shape_coverage(shape, height=10, width=10)
    assert p.empty and p.data.size == 0
    np.testing.assert_array_equal(p.to_full(10, 10), 0)
    # ... but within a pad of 3 px it appears on the padded canvas
    q = shape_coverage(shape, height=10, width=10, pad=3)
    assert not q.empty and q.data.max() > 0


# ---------------------------------------------------------------------------------------------
# Polygon and Circle against the references


def _box(p):
    return p.row0, p.row0 + p.shape[0], p.col0, p.col0 + p.shape[1]


@pytest.mark.parametrize("name", sorted(POLYGONS) + sorted(CIRCLES))
def test_exact_against_clipped_reference(name):
    shape = POLYGONS.get(name) or CIRCLES[name]
    p = shape_coverage(shape, height=12, width=13)
    ref = _reference(shape, *_box(p))
    np.testing.assert_allclose(p.data, ref, rtol=0, atol=F32)
    # the float64 kernel behind it is exact to rounding
    np.testing.assert_allclose(_coverage(shape, *_box(p)), ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["triangle", "arrow_concave", "star", "general", "integer"])
def test_brute_force_supersampling(name):
    shape = POLYGONS.get(name) or CIRCLES[name]
    p = shape_coverage(shape, height=12, width=13)
    ss = _supersample(shape, *_box(p))
    err = np.abs(p.data - ss)
    assert err.max() < SS_TOL


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_polygon_total_is_shoelace_area(name):
    shape = POLYGONS[name]
    p = shape_coverage(shape, height=12, width=13)
    assert _coverage(shape, *_box(p)).sum() == pytest.approx(shape.area(), rel=0, abs=1e-9)
    assert p.data.sum(dtype=np.float64) == pytest.approx(shape.area(), rel=0, abs=F32 * p.data.size)


@pytest.mark.parametrize("radius", [1e-3, 0.3, 0.5, 3.0, 5.7, 40.25])
def test_circle_total_is_pi_r2(radius):
    # the rasteriser is exact (no inscribed polygon): the stated bound is float64 rounding
    shape = Circle(center_x=50.37, center_y=49.81, radius=radius)
    p = shape_coverage(shape, height=100, width=100)
    assert _coverage(shape, *_box(p)).sum() == pytest.approx(
        math.pi * radius**2, rel=1e-12, abs=1e-12
    )


def test_large_polygon_and_circle_totals():
    # 1000 vertices over a ~500 px box (the brief's speed case) keep the shoelace total
    rng = np.random.default_rng(7)
    n = 1000
    radii = rng.uniform(150, 250, n)
    poly = _star(260.0, 255.0, radii.tolist(), rng.uniform(0, 0.8, n).tolist())
    p = shape_coverage(poly, height=600, width=600)
    assert p.shape[0] > 400 and p.shape[1] > 400
    assert _coverage(poly, *_box(p)).sum() == pytest.approx(poly.area(), rel=1e-13)
    disc = Circle(center_x=300.2, center_y=280.9, radius=250.3)
    q = shape_coverage(disc, height=600, width=600)
    assert _coverage(disc, *_box(q)).sum() == pytest.approx(disc.area(), rel=1e-13)


@pytest.mark.parametrize(
    "shape",
    [
        Polygon(vertices=[(p[0] + 4.5, p[1] - 3.2) for p in POLYGONS["star"].vertices]),
        Polygon(vertices=[(-3.3, -2.1), (8.2, 1.4), (2.6, 14.7)]),
        Circle(center_x=0.7, center_y=9.2, radius=4.4),
        Circle(center_x=11.1, center_y=-1.3, radius=3.9),
    ],
)
def test_partly_outside_is_clipped(shape):
    height, width = 10, 11
    p = shape_coverage(shape, height=height, width=width)
    assert p.row0 >= 0 and p.col0 >= 0
    assert p.row0 + p.shape[0] <= height and p.col0 + p.shape[1] <= width
    np.testing.assert_allclose(p.data, _reference(shape, *_box(p)), rtol=0, atol=F32)
    if isinstance(shape, Circle):
        inside = _disc_area(shape.center_x, shape.center_y, shape.radius, 0, 0, width, height)
    else:
        inside = _clip_area(shape.vertices, 0, 0, width, height)
    assert _coverage(shape, *_box(p)).sum() == pytest.approx(inside, abs=1e-9)
    assert inside < shape.area() - 1  # really partly outside


def test_padded_canvas_matches_reference():
    shape = Polygon(vertices=[(-2.7, 1.3), (3.1, -1.9), (4.2, 6.6)])
    p = shape_coverage(shape, height=5, width=5, pad=3)
    assert (p.row0, p.col0) == (-2, -3)
    np.testing.assert_allclose(p.data, _reference(shape, *_box(p)), rtol=0, atol=F32)


# ---------------------------------------------------------------------------------------------
# property tests

CANVAS = 16


@given(
    x=st.floats(-20, 30),
    y=st.floats(-20, 30),
    w=st.floats(0.01, 25),
    h=st.floats(0.01, 25),
)
@settings(max_examples=100, deadline=None)
def test_rect_property_inside_area(x, y, w, h):
    p = shape_coverage(Rect(x=x, y=y, width=w, height=h), height=CANVAS, width=CANVAS)
    inside = max(0.0, min(x + w, CANVAS) - max(x, 0)) * max(0.0, min(y + h, CANVAS) - max(y, 0))
    if p.empty:
        assert inside == 0
        return
    assert p.data.min() >= 0 and p.data.max() <= 1
    assert p.data.sum(dtype=np.float64) == pytest.approx(inside, abs=1e-5)


@st.composite
def _star_polygons(draw):
    n = draw(st.integers(4, 24))
    radii = draw(st.lists(st.floats(0.1, 12), min_size=n, max_size=n))
    jitter = draw(st.lists(st.floats(0, 0.8), min_size=n, max_size=n))
    cx = draw(st.floats(-6, CANVAS + 6))
    cy = draw(st.floats(-6, CANVAS + 6))
    return _star(cx, cy, radii, jitter)


@given(_star_polygons())
@settings(max_examples=80, deadline=None)
def test_polygon_property_inside_area(poly):
    p = shape_coverage(poly, height=CANVAS, width=CANVAS)
    inside = _clip_area(poly.vertices, 0, 0, CANVAS, CANVAS)
    if p.empty:
        assert inside == 0
        return
    assert p.data.min() >= 0 and p.data.max() <= 1
    assert _coverage(poly, *_box(p)).sum() == pytest.approx(inside, abs=1e-9)


@given(
    cx=st.floats(-8, CANVAS + 8),
    cy=st.floats(-8, CANVAS + 8),
    r=st.floats(0.01, 10),
)
@settings(max_examples=80, deadline=None)
def test_circle_property_inside_area(cx, cy, r):
    shape = Circle(center_x=cx, center_y=cy, radius=r)
    p = shape_coverage(shape, height=CANVAS, width=CANVAS)
    inside = _disc_area(cx, cy, r, 0, 0, CANVAS, CANVAS)
    if p.empty:
        assert inside == 0
        return
    assert p.data.min() >= 0 and p.data.max() <= 1
    assert _coverage(shape, *_box(p)).sum() == pytest.approx(inside, abs=1e-9)


_shape_lists = st.lists(
    st.one_of(
        st.builds(
            lambda x, y, w, h: Rect(x=x, y=y, width=w, height=h),
            st.floats(-6, 20),
            st.floats(-6, 20),
            st.floats(0.1, 12),
            st.floats(0.1, 12),
        ),
        st.builds(
            lambda x, y, r: Circle(center_x=x, center_y=y, radius=r),
            st.floats(-4, 20),
            st.floats(-4, 20),
            st.floats(0.1, 8),
        ),
        _star_polygons(),
    ),
    min_size=1,
    max_size=6,
)


@given(shapes=_shape_lists, sigma=st.sampled_from([0.0, 0.7, 1.5]))
@settings(max_examples=60, deadline=None)
def test_partition_of_unity(shapes, sigma):
    layers = layer_weights(shapes, height=CANVAS, width=CANVAS, blur_sigma_px=sigma)
    assert len(layers.patches) == len(shapes)
    for p in layers.patches:
        assert p.empty or (p.data.min() >= 0 and p.data.max() <= 1 + 1e-6)
    np.testing.assert_allclose(_total(layers), 1.0, rtol=0, atol=1e-6)


# ---------------------------------------------------------------------------------------------
# painter's order


def test_later_shape_hides_earlier():
    below = Rect(x=1, y=1, width=4, height=4)
    above = Rect(x=3, y=3, width=4, height=4)
    layers = layer_weights([below, above], height=8, width=8)
    w_below = layers.patches[0].to_full(8, 8)
    w_above = layers.patches[1].to_full(8, 8)
    np.testing.assert_array_equal(w_below[3:5, 3:5], 0)  # hidden where they overlap
    np.testing.assert_array_equal(w_below[1:3, 1:5], 1)
    np.testing.assert_array_equal(w_above[3:7, 3:7], 1)
    np.testing.assert_array_equal(layers.background[3:5, 3:5], 0)
    # the other order: the first rect now shows whole
    swapped = layer_weights([above, below], height=8, width=8)
    np.testing.assert_array_equal(swapped.patches[1].to_full(8, 8)[1:5, 1:5], 1)
    np.testing.assert_array_equal(swapped.patches[0].to_full(8, 8)[3:5, 3:5], 0)


def test_fractional_edges_composite_over():
    # pixel (2, 2): the lower rect covers it fully, the upper one covers its right half
    # (cols [2.5, 5)), so weight_upper = 0.5, weight_lower = 1 * (1 - 0.5), background 0;
    # pixel (2, 0): lower covers 0.25 (cols [0.75, 1)) -> 0.25 lower, 0.75 background
    lower = Rect(x=0.75, y=0, width=4.25, height=5)
    upper = Rect(x=2.5, y=2, width=2.5, height=1)
    layers = layer_weights([lower, upper], height=5, width=6)
    wl, wu = (p.to_full(5, 6) for p in layers.patches)
    assert (wl[2, 2], wu[2, 2], layers.background[2, 2]) == (0.5, 0.5, 0.0)
    assert (wl[2, 0], wu[2, 0], layers.background[2, 0]) == (0.25, 0.0, 0.75)
    assert (wl[2, 5], layers.background[2, 5]) == (0.0, 1.0)


def test_fractional_seam_is_the_documented_over_approximation():
    # the module docstring's example: two halves of pixel (0, 1) (seam at x = 1.5) give the
    # later shape 0.5, the earlier 0.5 (1 - 0.5) = 0.25 and the background 0.25
    left = Rect(x=0, y=0, width=1.5, height=1)
    right = Rect(x=1.5, y=0, width=1.5, height=1)
    layers = layer_weights([left, right], height=1, width=3)
    wl, wr = (p.to_full(1, 3)[0, 1] for p in layers.patches)
    assert (wl, wr, layers.background[0, 1]) == (0.25, 0.5, 0.25)


def test_weights_follow_the_over_formula():
    shapes = [POLYGONS["star"], CIRCLES["general"], Rect(x=2.2, y=3.7, width=5.1, height=2.3)]
    height, width = 12, 13
    cov = [
        shape_coverage(s, height=height, width=width).to_full(height, width).astype(np.float64)
        for s in shapes
    ]
    layers = layer_weights(shapes, height=height, width=width)
    for i in range(len(shapes)):
        expected = cov[i] * np.prod([1 - c for c in cov[i + 1 :]], axis=0)  # prod of none is 1
        np.testing.assert_allclose(layers.patches[i].to_full(height, width), expected, atol=1e-6)
    np.testing.assert_allclose(layers.background, np.prod([1 - c for c in cov], axis=0), atol=1e-6)


def test_background_image_and_single_shape():
    rng = np.random.default_rng(3)
    image = rng.uniform(0, 2, (9, 11))
    circle = Circle(center_x=5.2, center_y=4.1, radius=3.3)
    layers = layer_weights([circle], height=9, width=11, background=image)
    cov = shape_coverage(circle, height=9, width=11)
    np.testing.assert_array_equal(layers.patches[0].data, cov.data)
    assert layers.patches[0].slices == cov.slices
    np.testing.assert_allclose(layers.background, (1 - cov.to_full(9, 11)) * image, atol=1e-6)
    assert isinstance(layers, Layers) and (layers.height, layers.width) == (9, 11)
    assert layers.background.dtype == np.float32


def test_outside_shape_gives_empty_patch_in_place():
    layers = layer_weights(
        [Rect(x=1, y=1, width=2, height=2), Rect(x=20, y=1, width=2, height=2)], height=5, width=5
    )
    assert not layers.patches[0].empty and layers.patches[1].empty


# ---------------------------------------------------------------------------------------------
# blur


def _blurred_reference(shape, height, width, sigma):
    pad = math.ceil(4 * sigma)
    canvas = _on_canvas(
        shape_coverage(shape, height=height, width=width, pad=pad), height, width, pad
    )
    return ndimage.gaussian_filter(canvas, sigma, mode="constant", radius=pad)[pad:-pad, pad:-pad]


def test_blur_keeps_the_total_of_a_big_rect():
    rect = Rect(x=20.3, y=18.6, width=30.5, height=24.25)  # > 4 sigma from every frame edge
    layers = layer_weights([rect], height=64, width=72, blur_sigma_px=2.0)
    patch = layers.patches[0]
    assert patch.data.sum(dtype=np.float64) == pytest.approx(rect.area(), rel=1e-6)
    # it did blur: the rect spans rows 18..42 and cols 20..50 (25 x 31 px); blurred, the patch
    # grows by ceil(4 sigma) = 8 px on every side, and pixel (19, 21), fully covered before,
    # lost light to the outside (about 0.5 from the erf product at 0.9 and 1.3 px from the edges)
    assert (patch.row0, patch.col0, patch.shape) == (10, 12, (25 + 16, 31 + 16))
    assert shape_coverage(rect, height=64, width=72).to_full(64, 72)[19, 21] == 1
    assert patch.to_full(64, 72)[19, 21] < 0.75


@pytest.mark.parametrize("sigma", [0.4, 1.3, 1.5, 2.6])
def test_blur_against_scipy(sigma):
    shapes = [POLYGONS["arrow_concave"], Circle(center_x=-0.8, center_y=4.2, radius=1.1)]
    height, width = 12, 13
    layers = layer_weights(shapes, height=height, width=width, blur_sigma_px=sigma)
    # the circle is painted last, so its weight is its coverage: blurred it is scipy's blur of it
    np.testing.assert_allclose(
        layers.patches[1].to_full(height, width),
        _blurred_reference(shapes[1], height, width, sigma),
        atol=1e-6,
    )
    np.testing.assert_allclose(_total(layers), 1.0, atol=1e-6)


def test_point_just_outside_blurs_in():
    dot = Circle(center_x=-1.0, center_y=10.0, radius=0.2)
    assert layer_weights([dot], height=20, width=20).patches[0].empty
    layers = layer_weights([dot], height=20, width=20, blur_sigma_px=1.5)
    patch = layers.patches[0]
    assert not patch.empty and patch.col0 == 0
    full = patch.to_full(20, 20)
    assert full[10, 0] > 1e-3  # exp(-1.5^2 / (2 1.5^2)) of a 0.126 px^2 dot, over 2 pi 1.5^2
    np.testing.assert_allclose(full, _blurred_reference(dot, 20, 20, 1.5), atol=1e-7)
    np.testing.assert_allclose(_total(layers), 1.0, atol=1e-6)


def test_sigma_zero_is_identity():
    shapes = [POLYGONS["star"], CIRCLES["general"]]
    a = layer_weights(shapes, height=12, width=13, blur_sigma_px=0.0)
    b = layer_weights(shapes, height=12, width=13)
    for pa, pb in zip(a.patches, b.patches, strict=True):
        np.testing.assert_array_equal(pa.data, pb.data)
    top = shape_coverage(CIRCLES["general"], height=12, width=13)
    np.testing.assert_array_equal(a.patches[1].data, top.data)
    assert a.patches[1].slices == top.slices


def test_blurred_background_replicates_the_edge():
    rng = np.random.default_rng(11)
    image = rng.uniform(0.5, 1.5, (10, 14))
    layers = layer_weights([], height=10, width=14, blur_sigma_px=1.2, background=image)
    ref = ndimage.gaussian_filter(image, 1.2, mode="nearest", radius=math.ceil(4 * 1.2))
    np.testing.assert_allclose(layers.background, ref, rtol=1e-6)
    assert layers.patches == []


# ---------------------------------------------------------------------------------------------
# MaskPatch


def test_mask_patch_regions():
    data = np.arange(6, dtype=np.float64).reshape(2, 3)
    p = MaskPatch(row0=-1, col0=2, data=data)
    assert p.data.dtype == np.float32 and p.shape == (2, 3)
    assert (p.rows, p.cols) == (slice(-1, 1), slice(2, 5))
    assert p.slices == (p.rows, p.cols)
    full = p.to_full(3, 4)
    expected = np.zeros((3, 4), np.float32)
    expected[0, 2:4] = [3, 4]  # only row 0 and columns 2, 3 lie in the frame
    np.testing.assert_array_equal(full, expected)
    c = p.crop(3, 4)
    assert (c.row0, c.col0) == (0, 2)
    np.testing.assert_array_equal(c.data, [[3, 4]])
    assert p.crop(3, 2).empty and not p.empty


def test_mask_patch_is_read_only_but_leaves_the_callers_array():
    data = np.ones((2, 2), np.float32)
    p = MaskPatch(row0=0, col0=0, data=data)
    with pytest.raises(ValueError, match="read-only"):
        p.data[0, 0] = 3
    data[0, 0] = 2  # the caller's array stays writable (and is shared)
    assert p.data[0, 0] == 2


# ---------------------------------------------------------------------------------------------
# errors

RECT = Rect(x=0, y=0, width=1, height=1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"height": 0, "width": 4}, r"^height must be a positive integer, got 0$"),
        ({"height": 4, "width": -2}, r"^width must be a positive integer, got -2$"),
        ({"height": 2.5, "width": 4}, r"^height must be an integer, got 2.5$"),
        ({"height": True, "width": 4}, r"^height must be an integer, got True$"),
        ({"height": 4, "width": "4"}, r"^width must be an integer, got '4'$"),
        ({"height": 4, "width": 4, "pad": -1}, r"^pad must be an integer >= 0, got -1$"),
        ({"height": 4, "width": 4, "pad": 1.5}, r"^pad must be an integer, got 1.5$"),
    ],
)
def test_shape_coverage_refusals(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        shape_coverage(RECT, **kwargs)


def test_shape_coverage_refuses_non_shapes():
    with pytest.raises(
        ParameterError, match=r"^shape must be a Rect, Circle or Polygon, got \{'rect'"
    ):
        shape_coverage({"rect": [0, 0, 1, 1]}, height=4, width=4)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("shapes", "kwargs", "match"),
    [
        ([RECT], {"height": 0, "width": 4}, r"^height must be a positive integer, got 0$"),
        ([RECT], {"height": 4, "width": 4.0}, r"^width must be an integer, got 4.0$"),
        (
            [RECT],
            {"height": 4, "width": 4, "blur_sigma_px": -1},
            r"^blur_sigma_px must be >= 0, got -1$",
        ),
        (
            [RECT],
            {"height": 4, "width": 4, "blur_sigma_px": math.nan},
            r"^blur_sigma_px must be a finite",
        ),
        (
            [RECT],
            {"height": 4, "width": 4, "background": np.ones((4, 5))},
            r"^background must have shape \(height, width\) = \(4, 4\), got \(4, 5\)$",
        ),
        (
            [RECT],
            {"height": 4, "width": 4, "background": np.ones(4)},
            r"^background must have shape",
        ),
        (
            [RECT],
            {"height": 2, "width": 2, "background": [[1, np.nan], [1, 1]]},
            r"^background must be finite, got NaN or inf values$",
        ),
        (
            [RECT],
            {"height": 2, "width": 2, "background": [[1, -0.5], [1, 1]]},
            r"^background must be >= 0, got minimum -0.5$",
        ),
        (
            [RECT],
            {"height": 2, "width": 2, "background": "abc"},
            r"^background must be a \(2, 2\) array",
        ),
        (
            [RECT, "circle"],
            {"height": 4, "width": 4},
            r"^shapes\[1\] must be a Rect, Circle or Polygon, got 'circle'$",
        ),
        # a single shape instead of a sequence of shapes
        (RECT, {"height": 4, "width": 4}, r"^shapes must be a sequence of shapes, got Rect\("),
    ],
)
def test_layer_weights_refusals(shapes, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        layer_weights(shapes, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"row0": 1.5, "col0": 0, "data": np.ones((1, 1))}, r"^row0 must be an integer, got 1.5$"),
        (
            {"row0": 0, "col0": None, "data": np.ones((1, 1))},
            r"^col0 must be an integer, got None$",
        ),
        (
            {"row0": 0, "col0": 0, "data": np.ones(3)},
            r"^data must be a 2-D array, got shape \(3,\)$",
        ),
    ],
)
def test_mask_patch_refusals(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        MaskPatch(**kwargs)


def test_mask_patch_to_full_refuses_bad_size():
    with pytest.raises(ParameterError, match=r"^height must be a positive integer, got 0$"):
        MaskPatch(row0=0, col0=0, data=np.ones((1, 1))).to_full(0, 3)
