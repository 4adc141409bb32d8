# The library's mappings checked against formulas written out in NumPy (docs/conventions.md):
# the lat-long direction of each texel centre and the cube's major-axis face choice, the cube
# texel solid angle, and constant maps staying constant.
import math

import numpy as np
import pytest

import envmap


def latlong_directions(width, height):
    """Unit directions of the cell-grid texel centres of a lat-long map (OpenEXR's LatLongMap)."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    lon = (0.5 - u)[None, :] * 2 * np.pi
    lat = (0.5 - v)[:, None] * np.pi
    return np.stack(np.broadcast_arrays(np.sin(lon) * np.cos(lat), np.sin(lat), np.cos(lon) * np.cos(lat)), -1)


def test_latlong_texel_centres_see_the_right_cube_face():
    # A cube whose face i is the constant i, converted to lat-long with the nearest filter: each
    # texel holds the index of the face its direction's major axis picks (OpenGL 4.5, 8.13:
    # +X -X +Y -Y +Z -Z = 0..5).
    cube = np.repeat(np.arange(6, dtype=np.float32), 16 * 16).reshape(6, 16, 16, 1)
    ll = envmap.convert(envmap.EnvMap.from_array(cube, "cube"), to="latlong", size=128, filter="nearest")
    got = ll.pixels[0, :, :, 0]
    d = latlong_directions(128, 64)
    a = np.abs(d)
    axis = np.argmax(a, axis=-1)
    expected = 2 * axis + (np.take_along_axis(d, axis[..., None], -1)[..., 0] < 0)
    top2 = np.sort(a, axis=-1)[..., -2:]
    clear = top2[..., 1] - top2[..., 0] > 1e-3  # leave out texels on a face edge
    assert clear.mean() > 0.9
    assert np.array_equal(got[clear], expected[clear].astype(np.float32))


def test_face_to_direction_matches_the_latlong_formula():
    d = latlong_directions(16, 8)
    for j in range(8):
        for i in range(16):
            got = envmap.face_to_direction("latlong", 0, (i + 0.5) / 16, (j + 0.5) / 8)
            assert np.allclose(got, d[j, i], atol=1e-12)
            face, u, v = envmap.direction_to_face("latlong", *got)
            assert face == 0 and u == pytest.approx((i + 0.5) / 16) and v == pytest.approx((j + 0.5) / 8)


def cube_texel_solid_angles(n):
    """Solid angles of the cell-grid texels of an n x n cube face: the area of the spherical
    rectangle over [x0, x1] x [y0, y1] on the plane z = 1 is sum over corners of
    +-atan2(x y, sqrt(x^2 + y^2 + 1))."""
    e = np.linspace(-1.0, 1.0, n + 1)
    x, y = np.meshgrid(e, e)
    f = np.arctan2(x * y, np.sqrt(x * x + y * y + 1))
    return f[1:, 1:] - f[:-1, 1:] - f[1:, :-1] + f[:-1, :-1]


def test_cube_texel_solid_angle_closed_form():
    n = 12
    expected = cube_texel_solid_angles(n)
    sa = envmap.sampling_map("cube", n, "solid_angle")
    assert sa.shape == (6, n, n, 1)
    for face in range(6):
        assert np.allclose(sa.pixels[face, :, :, 0], expected, rtol=1e-6, atol=0)
    for (x, y) in [(0, 0), (3, 7), (11, 5)]:
        assert envmap.texel_solid_angle("cube", n, 2, x, y) == pytest.approx(expected[y, x], rel=1e-12)
    assert envmap.analyze("cube", n)["total_solid_angle"] == pytest.approx(4 * math.pi, rel=1e-12)


@pytest.mark.parametrize("to", ["cube", "latlong", "sphere", "paraboloid"])
@pytest.mark.parametrize("filter", ["nearest", "bilinear", "bicubic", "area"])
def test_constant_map_stays_constant(to, filter):
    value = np.array([0.25, 1.5, 3.0], np.float32)
    src = envmap.EnvMap.from_array(np.broadcast_to(value, (1, 16, 32, 3)), "latlong")
    out = envmap.convert(src, to=to, size=16, filter=filter)
    inside = np.array([[[out.texel_in_domain(f, x, y) for x in range(out.face_width)]
                        for y in range(out.face_height)] for f in range(out.faces)])
    assert np.allclose(out.pixels[inside], value, rtol=1e-6, atol=0)
