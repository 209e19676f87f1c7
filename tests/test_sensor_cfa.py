"""Tests of the colour filter arrays (flickervideo.sensor.cfa).

Where the expected values come from:

- tiles, kinds, index maps and plane names: written out by hand from the pattern strings and the
  naming rule of the module docstring (Bayer's Gr/Gb are the standard names: G on the red row,
  G on the blue row);
- demosaic: the independent reference is OpenCV's bilinear ``cv2.cvtColor(raw, COLOR_Bayer..2RGB)``
  on a uint16 image. OpenCV's two-letter codes name the 2x2 block at row 1, cols 1-2, so our RGGB
  (row 0 col 0 red) is ``COLOR_BayerBG2RGB`` = ``COLOR_BayerRGGB2RGB``, GRBG is
  ``COLOR_BayerGB2RGB`` = ``COLOR_BayerGRBG2RGB``, GBRG is ``COLOR_BayerGR2RGB`` =
  ``COLOR_BayerGBRG2RGB`` and BGGR is ``COLOR_BayerRG2RGB`` = ``COLOR_BayerBGGR2RGB`` (checked
  below on a flat three-colour mosaic). OpenCV rounds its uint16 output, so the float result
  differs by at most half a code away from the one-pixel border, where OpenCV has its own rule;
- constants and linear ramps: bilinear interpolation reproduces them exactly (a property of the
  method, not of the code).
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flickervideo.errors import ParameterError
from flickervideo.isp import demosaic
from flickervideo.sensor import CFA, CFA_PATTERNS, CHANNEL_KINDS, Plane, mosaic

RGB_IR = "RGBGGIGIBGRGGIGI"  # a 4x4 RGB-IR tile (R and B twice, I four times)
MIXED = "RCRRBCBBGGGGGGGG"  # 4x4 tile where C gets letter suffixes, R and G numbers

OPENCV_BAYER = {
    "RGGB": cv2.COLOR_BayerBG2RGB,
    "GRBG": cv2.COLOR_BayerGB2RGB,
    "GBRG": cv2.COLOR_BayerGR2RGB,
    "BGGR": cv2.COLOR_BayerRG2RGB,
}


def smooth_scene(height: int, width: int) -> dict[str, np.ndarray]:
    """Smooth, different images per kind, in the range of a 16-bit sensor."""
    r, c = np.mgrid[0:height, 0:width].astype(np.float64)
    return {
        "R": 20000 + 15000 * np.sin(r / 9) * np.cos(c / 13),
        "G": 30000 + 20000 * np.cos(r / 11 + c / 17),
        "B": 25000 + 10000 * np.sin((r + c) / 15),
        "C": 40000 + 9000 * np.sin(r / 7 - c / 19),
        "I": 10000 + 5000 * np.cos(c / 10),
    }


# --- patterns, tiles, kinds ----------------------------------------------------------------


def test_named_patterns_are_the_documented_ones():
    assert tuple(CFA_PATTERNS) == (
        "RGGB",
        "GRBG",
        "GBRG",
        "BGGR",
        "RCCC",
        "RCCB",
        "RCCG",
        "RGBC",
        "mono",
    )
    assert CHANNEL_KINDS == ("R", "G", "B", "C", "Y", "M", "T", "I")


def test_tile_and_kinds():
    cfa = CFA("RGBC")
    np.testing.assert_array_equal(cfa.tile, [["R", "G"], ["B", "C"]])
    assert cfa.kinds == ("R", "G", "B", "C")
    assert CFA("RCCB").kinds == ("R", "C", "B")
    assert CFA("BGGR").kinds == ("B", "G", "R")
    mono = CFA("mono")
    assert mono.pattern == "C"
    assert mono.name == "mono"
    assert mono.tile.shape == (1, 1)
    assert mono.kinds == ("C",)
    assert repr(mono) == "CFA('mono')"
    assert CFA(RGB_IR).tile.shape == (4, 4)
    assert CFA(RGB_IR).kinds == ("R", "G", "B", "I")


def test_cfa_is_frozen_and_compares_by_letters():
    assert CFA("RGGB") == CFA("RGGB")
    assert hash(CFA("RCCB")) == hash(CFA("RCCB"))
    assert CFA("RGGB") != CFA("BGGR")
    with pytest.raises(dataclasses.FrozenInstanceError):
        CFA("RGGB").pattern = "BGGR"  # type: ignore[misc]


def test_tile_is_a_copy():
    cfa = CFA("RGGB")
    cfa.tile[0, 0] = "B"
    assert cfa.tile[0, 0] == "R"


# --- plane names ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("pattern", "expected"),
    [
        ("RGGB", [("R", 0, 0), ("Gr", 0, 1), ("Gb", 1, 0), ("B", 1, 1)]),
        ("GRBG", [("Gr", 0, 0), ("R", 0, 1), ("B", 1, 0), ("Gb", 1, 1)]),
        ("GBRG", [("Gb", 0, 0), ("B", 0, 1), ("R", 1, 0), ("Gr", 1, 1)]),
        ("BGGR", [("B", 0, 0), ("Gb", 0, 1), ("Gr", 1, 0), ("R", 1, 1)]),
        ("RCCB", [("R", 0, 0), ("Cr", 0, 1), ("Cb", 1, 0), ("B", 1, 1)]),
        ("RCCG", [("R", 0, 0), ("Cr", 0, 1), ("Cg", 1, 0), ("G", 1, 1)]),
        ("RCCC", [("R", 0, 0), ("C1", 0, 1), ("C2", 1, 0), ("C3", 1, 1)]),
        ("RGBC", [("R", 0, 0), ("G", 0, 1), ("B", 1, 0), ("C", 1, 1)]),
        ("mono", [("C", 0, 0)]),
    ],
)
def test_plane_names(pattern, expected):
    planes = CFA(pattern).planes
    assert planes == [Plane(*p) for p in expected]


def test_plane_names_custom_4x4():
    # RGB-IR: R and B have two other kinds in their rows -> numbers; every G row holds both R
    # or B and I ... -> numbers; the I rows hold only G, the same letter for all four -> numbers
    names = [p.name for p in CFA(RGB_IR).planes]
    assert names == [
        "R1", "G1", "B1", "G2",
        "G3", "I1", "G4", "I2",
        "B2", "G5", "R2", "G6",
        "G7", "I3", "G8", "I4",
    ]  # fmt: skip
    # C at (0, 1) is on an R row, C at (1, 1) on a B row: Cr, Cb; three R on one row: numbers
    names = [p.name for p in CFA(MIXED).planes]
    assert names == [
        "R1", "Cr", "R2", "R3",
        "B1", "Cb", "B2", "B3",
        "G1", "G2", "G3", "G4",
        "G5", "G6", "G7", "G8",
    ]  # fmt: skip
    planes = CFA(MIXED).planes
    assert planes[5] == Plane("Cb", 1, 1)
    assert planes[15] == Plane("G8", 3, 3)


# --- index and kind maps -------------------------------------------------------------------


def test_index_map_bayer_by_hand():
    np.testing.assert_array_equal(
        CFA("RGGB").index_map(3, 5),
        [[0, 1, 0, 1, 0], [1, 2, 1, 2, 1], [0, 1, 0, 1, 0]],
    )
    # GBRG: kinds (G, B, R)
    np.testing.assert_array_equal(CFA("GBRG").index_map(2, 2), [[0, 1], [2, 0]])
    np.testing.assert_array_equal(CFA("mono").index_map(2, 3), np.zeros((2, 3)))


def test_kind_map_rccb_and_4x4():
    np.testing.assert_array_equal(
        CFA("RCCB").kind_map(2, 4), [["R", "C", "R", "C"], ["C", "B", "C", "B"]]
    )
    km = CFA(RGB_IR).kind_map(8, 8)
    assert km.shape == (8, 8)
    assert "".join(km[:4, :4].ravel()) == RGB_IR
    np.testing.assert_array_equal(km[4:, 4:], km[:4, :4])
    assert km[5, 3] == "I" and km[6, 2] == "R"


@pytest.mark.parametrize("bad", [0, -1, 2.0, True, None])
def test_index_map_size_errors(bad):
    with pytest.raises(ParameterError, match=r"height must be an integer >= 1"):
        CFA("RGGB").index_map(bad, 4)


# --- plane views ---------------------------------------------------------------------------


def test_plane_is_the_subsampled_view():
    frame = np.arange(4 * 6).reshape(4, 6)
    cfa = CFA("RGGB")
    gb = cfa.plane(frame, "Gb")
    np.testing.assert_array_equal(gb, [[6, 8, 10], [18, 20, 22]])
    assert gb.shape == (2, 3)
    assert np.shares_memory(gb, frame)
    np.testing.assert_array_equal(cfa.plane(frame, "B"), frame[1::2, 1::2])
    stack = np.stack([frame, 10 * frame])  # leading axes are kept
    np.testing.assert_array_equal(cfa.plane(stack, "R")[1], 10 * frame[::2, ::2])
    np.testing.assert_array_equal(CFA("mono").plane(frame, "C"), frame)


def test_plane_4x4():
    frame = np.arange(8 * 8).reshape(8, 8)
    np.testing.assert_array_equal(CFA(RGB_IR).plane(frame, "R2"), frame[2::4, 2::4])


def test_plane_unknown_name():
    with pytest.raises(
        ParameterError, match=r"plane 'G' is invalid, it must be one of \('R', 'Gr'"
    ):
        CFA("RGGB").plane(np.zeros((4, 4)), "G")
    with pytest.raises(ParameterError, match=r"frame must have at least 2 axes"):
        CFA("RGGB").plane(np.zeros(4), "R")


# --- mosaic ----------------------------------------------------------------------------------


@pytest.mark.parametrize("pattern", [*CFA_PATTERNS, RGB_IR, MIXED])
def test_pure_red_scene_lights_only_red_sites(pattern):
    cfa = CFA(pattern)
    h, w = 8, 12
    scene = {k: np.zeros((h, w)) for k in CHANNEL_KINDS}
    scene["R"] = np.full((h, w), 100.0)
    raw = mosaic(scene, cfa)
    red = cfa.kind_map(h, w) == "R"
    assert raw.shape == (h, w)
    np.testing.assert_array_equal(raw[red], 100.0)
    np.testing.assert_array_equal(raw[~red], 0.0)
    assert red.any() == ("R" in cfa.kinds)  # mono has no red site at all


def test_mosaic_takes_each_pixel_from_its_kind():
    cfa = CFA("RCCB")
    raw = mosaic({"R": 1.0, "C": np.full((2, 4), 2.0), "B": 3.0}, cfa)  # broadcasting
    np.testing.assert_array_equal(raw, [[1, 2, 1, 2], [2, 3, 2, 3]])
    stack = mosaic({"R": np.ones((3, 2, 4)), "C": 0.0, "B": 0.0}, cfa)
    assert stack.shape == (3, 2, 4)
    np.testing.assert_array_equal(stack[2], [[1, 0, 1, 0], [0, 0, 0, 0]])


def test_mosaic_missing_kind():
    with pytest.raises(ParameterError, match=r"mosaic needs an image for every kind .*missing B"):
        mosaic({"R": np.zeros((2, 2)), "G": np.zeros((2, 2))}, CFA("RGGB"))
    with pytest.raises(ParameterError, match=r"at least 2 axes"):
        mosaic({"C": np.zeros(4)}, CFA("mono"))


# --- demosaic --------------------------------------------------------------------------------


def test_opencv_codes_match_our_names():
    # a flat three-colour mosaic: OpenCV returns the three levels exactly where our name says so
    levels = {"R": 1000.0, "G": 20000.0, "B": 40000.0}
    for pattern, code in OPENCV_BAYER.items():
        raw = mosaic({k: np.full((8, 8), v) for k, v in levels.items()}, CFA(pattern))
        rgb = cv2.cvtColor(raw.astype(np.uint16), code)
        np.testing.assert_array_equal(rgb[3, 3], [1000, 20000, 40000])


@pytest.mark.parametrize("pattern", list(OPENCV_BAYER))
def test_demosaic_matches_opencv_bilinear(pattern):
    cfa = CFA(pattern)
    scene = smooth_scene(64, 80)
    raw = np.rint(mosaic(scene, cfa)).astype(np.uint16)
    ref = cv2.cvtColor(raw, OPENCV_BAYER[pattern]).astype(np.float64)
    out = demosaic(raw, cfa)
    for i, kind in enumerate("RGB"):
        diff = np.abs(out[kind].astype(np.float64) - ref[..., i])[1:-1, 1:-1]
        assert diff.max() <= 0.5 + 1e-3, (kind, diff.max())  # OpenCV rounds to uint16
    # the test can fail: the wrong OpenCV phase is far off
    wrong = cv2.cvtColor(raw, OPENCV_BAYER["BGGR" if pattern == "RGGB" else "RGGB"])
    assert np.abs(out["R"] - wrong[..., 0])[1:-1, 1:-1].max() > 100


@pytest.mark.parametrize("pattern", [*CFA_PATTERNS, RGB_IR, MIXED])
def test_demosaic_keeps_raw_at_own_sites(pattern):
    cfa = CFA(pattern)
    rng = np.random.default_rng(5)
    raw = rng.integers(0, 2**24, size=(12, 16)).astype(np.float32)  # 24-bit HDR range
    out = demosaic(raw, cfa)
    assert list(out) == list(cfa.kinds)
    km = cfa.kind_map(12, 16)
    for kind, img in out.items():
        assert img.dtype == np.float32 and img.shape == (12, 16)
        np.testing.assert_array_equal(img[km == kind], raw[km == kind])
    np.testing.assert_array_equal(mosaic(out, cfa), raw)


@pytest.mark.parametrize("pattern", [*CFA_PATTERNS, RGB_IR, MIXED])
def test_demosaic_of_a_constant_is_constant(pattern):
    out = demosaic(np.full((13, 17), 1234.5), CFA(pattern))  # odd size: partial tiles
    for img in out.values():
        np.testing.assert_allclose(img, 1234.5, rtol=1e-6)


@pytest.mark.parametrize(
    ("pattern", "kinds"),
    [*((p, CFA(p).kinds) for p in CFA_PATTERNS), (RGB_IR, ("G", "I"))],
)
def test_demosaic_reproduces_a_linear_ramp_in_the_interior(pattern, kinds):
    # bilinear interpolation is exact for a plane a + b row + c col wherever the window holds
    # sites symmetric about the pixel: rectangular and checkerboard lattices (every kind of the
    # named patterns, G and I of RGB-IR; its diagonal R and B lattices are not); the border
    # reflects and is excluded
    cfa = CFA(pattern)
    r, c = np.mgrid[0:24, 0:32].astype(np.float64)
    ramp = 100.0 + 3.0 * r + 5.0 * c
    out = demosaic(ramp, cfa)
    m = cfa.size
    for kind in kinds:
        np.testing.assert_allclose(out[kind][m:-m, m:-m], ramp[m:-m, m:-m], rtol=1e-6, err_msg=kind)
    if pattern == RGB_IR:  # and the diagonal lattice is off by up to one pixel's slope
        err = np.abs(out["R"] - ramp)[m:-m, m:-m].max()
        assert 0.5 < err <= 3.0 + 5.0


def test_demosaic_weights_by_hand():
    # the tent kernel's weights, written out: RCCC at the R site (2, 2), the C value is
    # (2 x the four edge neighbours + the four diagonal ones) / 12: kernel [1, 2, 1] x [1, 2, 1]
    raw = np.arange(36, dtype=np.float64).reshape(6, 6) ** 2
    out = demosaic(raw, CFA("RCCC"))["C"]
    edges = raw[1, 2] + raw[3, 2] + raw[2, 1] + raw[2, 3]
    diagonals = raw[1, 1] + raw[1, 3] + raw[3, 1] + raw[3, 3]
    assert out[2, 2] == pytest.approx((2 * edges + diagonals) / 12, rel=1e-6)
    # a kind at one position of a 4x4 tile: half-width 4, i.e. bilinear between the four
    # surrounding sites: at (1, 1) between R sites (0, 0), (0, 4), (4, 0), (4, 4) the weights
    # are (3/4)(3/4), (3/4)(1/4), (1/4)(3/4), (1/4)(1/4)
    cfa = CFA("R" + "C" * 15)
    raw = np.random.default_rng(2).uniform(0, 1000, size=(12, 12))
    r = demosaic(raw, cfa)["R"]
    expected = (9 * raw[0, 0] + 3 * raw[0, 4] + 3 * raw[4, 0] + raw[4, 4]) / 16
    assert r[1, 1] == pytest.approx(expected, rel=1e-6)
    assert r[2, 6] == pytest.approx((raw[0, 4] + raw[0, 8] + raw[4, 4] + raw[4, 8]) / 4, rel=1e-6)


def test_demosaic_nan_spreads_only_within_its_kind_and_window():
    raw = np.full((8, 8), 100.0)
    raw[4, 4] = np.nan  # an R site of RGGB
    out = demosaic(raw, CFA("RGGB"))
    assert np.isfinite(out["G"]).all() and np.isfinite(out["B"]).all()
    nan_at = np.argwhere(np.isnan(out["R"]))
    assert nan_at.min(axis=0).tolist() == [3, 3] and nan_at.max(axis=0).tolist() == [5, 5]


def test_demosaic_leading_axes():
    cfa = CFA("RCCB")
    rng = np.random.default_rng(1)
    stack = rng.uniform(0, 1000, size=(2, 3, 6, 8))
    out = demosaic(stack, cfa)
    assert out["C"].shape == (2, 3, 6, 8)
    one = demosaic(stack[1, 2], cfa)
    for kind in cfa.kinds:
        np.testing.assert_array_equal(out[kind][1, 2], one[kind])


def test_demosaic_errors():
    with pytest.raises(ParameterError, match=r"raw must be at least one CFA tile \(4x4\), got 3x8"):
        demosaic(np.zeros((3, 8)), CFA(RGB_IR))
    with pytest.raises(ParameterError, match=r"raw must have at least 2 axes"):
        demosaic(np.zeros(8), CFA("RGGB"))


@settings(max_examples=40, deadline=None)
@given(
    letters=st.lists(st.sampled_from(CHANNEL_KINDS), min_size=4, max_size=4)
    | st.lists(st.sampled_from(CHANNEL_KINDS), min_size=16, max_size=16),
    seed=st.integers(0, 2**32 - 1),
)
def test_any_custom_pattern_round_trips(letters, seed):
    # for any tile: plane names are unique, one per position; demosaic keeps every raw value
    cfa = CFA("".join(letters))
    planes = cfa.planes
    assert len(planes) == len(letters)
    assert len({p.name for p in planes}) == len(planes)
    raw = np.random.default_rng(seed).uniform(0, 1e6, size=(9, 10))
    out = demosaic(raw, cfa)
    assert all(np.isfinite(v).all() for v in out.values())
    np.testing.assert_array_equal(mosaic(out, cfa), raw.astype(np.float32))


# --- errors ----------------------------------------------------------------------------------


def test_unknown_name_lists_the_valid_names():
    with pytest.raises(
        ParameterError,
        match=r"cfa pattern 'bayer' is invalid, it must be one of \('RGGB', 'GRBG', 'GBRG', "
        r"'BGGR', 'RCCC', 'RCCB', 'RCCG', 'RGBC', 'mono'\), or a custom string of 4",
    ):
        CFA("bayer")


@pytest.mark.parametrize(
    ("pattern", "message"),
    [
        ("RGXB", r"cfa pattern 'RGXB': letter 'X' at position 2 is not a channel kind"),
        ("rggb", r"letter 'r' at position 0 is not a channel kind, it must be one of R, G, B"),
        ("RGGBRGGBRGGBRGGW", r"letter 'W' at position 15"),
        ("RGB", r"cfa pattern 'RGB' has 3 letters, a custom pattern must have 4 \(2x2 tile\)"),
        ("RGGBR", r"has 5 letters"),
        ("C" * 9, r"has 9 letters"),
        ("", r"cfa pattern '' is invalid"),
        ("Mono", r"letter 'o' at position 1 .*named pattern: 'RGGB', .*'mono'\)"),
    ],
)
def test_bad_custom_strings(pattern, message):
    with pytest.raises(ParameterError, match=message):
        CFA(pattern)


@pytest.mark.parametrize("pattern", [None, 4, ["R", "G", "G", "B"]])
def test_non_string_pattern(pattern):
    with pytest.raises(ParameterError, match=r"cfa pattern must be a string"):
        CFA(pattern)
