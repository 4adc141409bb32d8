# The module computes what the CLI computes: the same files read the same, converted with the
# same options, give bit-identical pixels.
import pathlib

import numpy as np
import pytest

import envmap


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("to, size, extra, py", [
    ("cube", 32, [], {}),
    ("sphere", 48, ["--filter", "area", "--rotate", "90,10,0"], {"filter": "area", "rotate": (90, 10, 0)}),
    ("paraboloid", 24, ["--filter", "bicubic", "--outside", "zero"], {"filter": "bicubic", "outside": "zero"}),
    ("latlong", 64, ["--filter", "nearest", "--layout", "single"], {"filter": "nearest"}),
])
def test_convert_matches_cli(tmp_path, forest, cli, to, size, extra, py):
    out_cli = tmp_path / f"cli_{to}.exr"
    cli("convert", forest, out_cli, "--to", to, "--size", size, "--quiet", *extra)
    layout = extra[extra.index("--layout") + 1] if "--layout" in extra else "auto"
    layout, grid = envmap.output_target(to, str(out_cli), layout)
    m = envmap.convert(envmap.read(forest), to=to, size=size, grid=grid, **py)
    out_py = tmp_path / f"py_{to}.exr"
    report = envmap.write(m, str(out_py), layout=layout)
    assert report["files"] == [str(out_py)]
    from_cli = envmap.read(str(out_cli))
    assert (from_cli.format, from_cli.grid, from_cli.size) == (to, grid, size)
    assert same_bits(from_cli, m), "convert() differs from envmap convert"
    assert same_bits(from_cli, envmap.read(str(out_py))), "write() + read() changed the pixels"


def test_written_file_reads_back_tagged(tmp_path, forest):
    m = envmap.convert(envmap.read(forest), to="cube", size=16, grid="node")
    path = str(tmp_path / "c.exr")
    envmap.write(m, path)
    info = envmap.info(path)
    assert info["exr_envmap"] == "cube"
    assert (info["format"], info["layout"], info["grid"]) == ("cube", "exr", "node")
    back = envmap.read(path)
    assert back.layout == "exr" and same_bits(back, m)


def test_separate_faces_round_trip(tmp_path, forest):
    m = envmap.convert(envmap.read(forest), to="cube", size=8)
    envmap.write(m, str(tmp_path / "face_%.exr"), layout="separate")
    assert len(list(tmp_path.glob("face_*.exr"))) == 6
    assert same_bits(envmap.read(str(tmp_path / "face_%.exr")), m)


def test_separate_faces_in_other_namings(tmp_path, forest):
    m = envmap.convert(envmap.read(forest), to="cube", size=8)
    for naming, first in (("short", "px"), ("long", "posx"), ("words", "right")):
        folder = tmp_path / naming
        folder.mkdir()
        files = envmap.write(m, str(folder / "sky_%.exr"), face_names=naming)["files"]
        assert files[0] == str(folder / ("sky_" + first + ".exr")) and len(files) == 6
        assert same_bits(envmap.read(str(folder / "sky_%.exr")), m)


def test_names_are_the_clis(forest):
    # Case, '-' and '_' are ignored and aliases parse, as on the command line.
    src = envmap.read(forest)
    a = envmap.convert(src, to="Lat-Long", size=16, filter="LINEAR")
    b = envmap.convert(src, to="equirect", size=16, filter="bilinear")
    assert a.format == "latlong" and same_bits(a, b)
    assert envmap.mode_names("filter") == ["nearest", "bilinear", "bicubic", "area"]


def test_threads_do_not_change_the_output(forest):
    src = envmap.read(forest)
    one = envmap.convert(src, to="sphere", size=32, filter="area", threads=1)
    all_ = envmap.convert(src, to="sphere", size=32, filter="area", threads=0)
    assert same_bits(one, all_)


def test_gpu_device_agrees_with_cpu(forest):
    if not envmap.gpu_available():
        pytest.skip("no headless OpenGL 4.5 context")
    src = envmap.read(forest)
    gpu = envmap.convert(src, to="cube", size=32, device="gpu")
    cpu = envmap.convert(src, to="cube", size=32, device="cpu")
    assert gpu.shape == cpu.shape
    # docs/gpu.md: the GPU and CPU agree to ~1e-4 relative; a loose bound on the whole map.
    assert np.abs(gpu.pixels - cpu.pixels).max() <= 1e-3 * np.abs(cpu.pixels).max()


def test_read_says_how_the_map_was_decided(tmp_path, forest):
    # The bundled sample is untagged 2:1: its format is the aspect ratio's guess.
    m, info = envmap.read(forest, with_info=True)
    assert m.format == "latlong"
    assert info["decided"]["format"] == "aspect-ratio"
    m, info = envmap.read(forest, format="latlong", with_info=True)
    assert info["decided"]["format"] == "option"
    path = str(tmp_path / "c.exr")
    envmap.write(envmap.convert(m, to="cube", size=8), path)
    _, info = envmap.read(path, with_info=True)
    assert (info["decided"]["format"], info["decided"]["layout"], info["decided"]["grid"]) == ("tag", "tag", "tag")
    assert envmap.info(path)["decided"]["format"] == "tag"
    assert isinstance(envmap.read(path), envmap.EnvMap)


@pytest.mark.parametrize("convention, to", [("three", "cube"), ("ffmpeg", "cube"), ("blender", "latlong"),
                                            ("unity", "latlong"), ("openexr", "cube")])
def test_convention_matches_cli(tmp_path, forest, cli, convention, to):
    # The convention keyword is the CLI's --convention: the same texels, the same layout and
    # grid, the same envmap:convention tag; reading the file back gives the map in that
    # convention, and converting it into the same convention copies it.
    out_cli = tmp_path / f"cli_{convention}.exr"
    cli("convert", forest, out_cli, "--from", "latlong", "--to", to, "--size", 32, "--quiet", "--convention", convention)
    layout, grid = envmap.output_target(to, str(out_cli), convention=convention)
    m = envmap.convert(envmap.read(forest, format="latlong"), to=to, size=32, grid=grid, convention=convention)
    assert m.convention == convention
    from_cli = envmap.read(str(out_cli))
    assert from_cli.convention == convention and from_cli.layout == layout
    assert same_bits(from_cli, m)
    back = envmap.convert(from_cli, to=to, size=32, grid=grid, convention=convention, filter="nearest")
    assert same_bits(back, m)
    as_gl = envmap.convert(from_cli, to=to, size=32, grid=grid, filter="nearest")
    assert as_gl.convention == "opengl"
    if convention != "openexr":  # its texels are OpenGL's
        assert not same_bits(as_gl, m)


def test_convention_face_names_and_errors(tmp_path, forest):
    m = envmap.convert(envmap.read(forest, format="latlong"), to="cube", size=8, convention="three")
    report = envmap.write(m, str(tmp_path / "sky_%.exr"))
    assert [pathlib.Path(f).name for f in report["files"]] == [f"sky_{n}.exr" for n in ("px", "nx", "py", "ny", "pz", "nz")]
    assert envmap.read(str(tmp_path / "sky_%.exr")).convention == "three"
    info = envmap.info(str(tmp_path / "sky_px.exr"))
    assert info["convention"] == "three" and info["decided"]["convention"] == "tag"
    m2, info2 = envmap.read(str(tmp_path / "sky_%.exr"), with_info=True, convention="opengl")
    assert m2.convention == "opengl" and info2["decided"]["convention"] == "option"
    with pytest.raises(envmap.UsageError, match="convention pbrt defines no cube maps"):
        envmap.convert(m, to="cube", convention="pbrt")
    assert envmap.mode_names("convention")[:2] == ["opengl", "opengl-ktx"]
    with pytest.raises(envmap.UsageError, match="unknown convention"):
        envmap.read(str(tmp_path / "sky_%.exr"), convention="maya")
