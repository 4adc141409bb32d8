# Pixels cross the boundary without copies: a map's array is its C++ storage, and the same
# memory is what convert() and write() read.
import gc

import numpy as np

import envmap


def test_read_map_exposes_its_storage(forest):
    m = envmap.read(forest)
    a = np.asarray(m)               # buffer protocol
    b = m.pixels                    # array with the map as base
    assert a.dtype == np.float32 and b.dtype == np.float32
    assert a.shape == b.shape == m.shape == (1, m.face_height, m.face_width, m.channels)
    assert np.shares_memory(a, b)
    assert a.__array_interface__["data"][0] == b.__array_interface__["data"][0]
    assert a.flags["C_CONTIGUOUS"] and a.flags["WRITEABLE"]


def test_converted_map_is_not_copied(forest):
    c = envmap.convert(envmap.read(forest), to="cube", size=16)
    assert c.shape == (6, 16, 16, 3)
    assert np.shares_memory(np.asarray(c), c.pixels)
    assert np.shares_memory(c.pixels, c.pixels)  # every access views the same storage
    # Edits through NumPy are edits of the map.
    c.pixels[2, 0, 0, :] = 7.0
    assert np.asarray(c)[2, 0, 0, 1] == 7.0


def test_convert_reads_the_memory_numpy_wrote(forest):
    m = envmap.read(forest)
    m.pixels[...] = 0.5             # in place, through the shared array
    c = envmap.convert(m, to="cube", size=8, filter="nearest")
    assert np.all(c.pixels == 0.5)


def test_array_keeps_its_map_alive(forest):
    a = envmap.convert(envmap.read(forest), to="latlong", size=32).pixels
    expected = a.copy()
    gc.collect()
    junk = [envmap.convert(envmap.read(forest), to="cube", size=32) for _ in range(3)]
    del junk
    gc.collect()
    assert np.array_equal(a, expected)
    assert isinstance(a.base, envmap.EnvMap)


def test_preview_image_is_not_copied(forest):
    img = envmap.preview(envmap.read(forest), size=(24, 16), device="cpu")
    assert img.shape == (16, 24, 3) and img.dtype == np.float32
    # The rendered image itself, owned by a capsule that frees it with the array.
    assert type(img.base).__name__ == "PyCapsule" and img.flags["C_CONTIGUOUS"]


def test_from_array_copies_once(forest):
    # envmap::Image owns its pixels: an array coming in is copied once, and the map is then
    # independent of it (documented in docs/python.md).
    arr = np.random.default_rng(1).random((6, 8, 8, 4), dtype=np.float32)
    m = envmap.EnvMap.from_array(arr, "cube")
    assert m.shape == arr.shape and np.array_equal(m.pixels, arr)
    assert not np.shares_memory(m.pixels, arr)
    arr[...] = 0
    assert not np.array_equal(m.pixels, arr)
    # Other dtypes and a one-face format given as (h, w, c).
    ll = envmap.EnvMap.from_array(np.ones((4, 8, 3), dtype=np.float64), "latlong")
    assert ll.shape == (1, 4, 8, 3) and ll.size == 8
