# bake() and preview() against the CLI, and the analytic case of a constant environment.
import numpy as np
import pytest

import envmap


def test_mirror_sphere_in_a_constant_environment_is_constant():
    value = np.array([0.25, 0.5, 2.0], np.float32)
    env = envmap.EnvMap.from_array(np.broadcast_to(value, (6, 8, 8, 3)), "cube")
    img = envmap.preview(env, size=32, device="cpu", material="mirror")
    assert img.shape == (32, 32, 3)
    assert np.allclose(img, value, rtol=1e-5)
    brighter = envmap.preview(env, size=32, device="cpu", exposure=1.0)
    assert np.allclose(brighter, 2 * value, rtol=1e-5)


def test_preview_matches_cli(tmp_path, forest, cli):
    out = tmp_path / "shot.exr"
    cli("preview", forest, out, "--size", "40x24", "--device", "cpu", "--material", "fresnel", "--quiet")
    img = envmap.preview(envmap.read(forest), size=(40, 24), device="cpu", material="fresnel")
    from_cli = envmap.read_image(str(out))
    # The CLI writes an .exr preview as float RGB: the same bits.
    assert from_cli.shape == img.shape and from_cli.tobytes() == img.tobytes()


@pytest.mark.skipif(not envmap.features()["embree"], reason="Embree is not built in")
def test_bake_matches_cli(tmp_path, data, cli):
    scene = str(data / "scenes" / "room" / "room.obj")
    out = tmp_path / "probe.exr"
    cli("bake", scene, out, "--at", "0,1,0", "--size", "8", "--quiet")
    layout, grid = envmap.output_target("cube", str(out))
    seen = []
    cube = envmap.bake(scene, at=(0, 1, 0), size=8, grid=grid, progress=seen.append)
    assert cube.shape == (6, 8, 8, 3) and seen
    assert envmap.read(str(out)).pixels.tobytes() == cube.pixels.tobytes()
    with pytest.raises(envmap.CancelledError):
        envmap.bake(scene, at=(0, 1, 0), size=8, progress=lambda f: False)


def test_bad_scene_is_an_input_error(tmp_path):
    with pytest.raises(envmap.InputError):
        envmap.bake(str(tmp_path / "missing.obj"))
