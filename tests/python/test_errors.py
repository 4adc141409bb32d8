# envmap::Error reaches Python as envmap.Error, of the subclass of its kind, with the message.
import math

import numpy as np
import pytest

import envmap


def test_missing_file_is_an_input_error(tmp_path):
    missing = str(tmp_path / "nothing.exr")
    with pytest.raises(envmap.InputError) as e:
        envmap.read(missing)
    assert isinstance(e.value, envmap.Error)
    assert e.value.kind == "input"
    assert missing in str(e.value) and e.value.message == str(e.value)


def test_bad_format_name_is_a_usage_error(forest):
    with pytest.raises(envmap.UsageError) as e:
        envmap.convert(envmap.read(forest), to="cubemapp")
    assert e.value.kind == "usage"
    assert isinstance(e.value, ValueError)
    # parseModeOrThrow's message: the option, the name and the valid names.
    assert "to: unknown format 'cubemapp'; expected cube, latlong, sphere, paraboloid, octahedral-equal-area, octahedral or eac" in str(e.value)


@pytest.mark.parametrize("call", [
    lambda m: envmap.convert(m, to="cube", filter="sharp"),
    lambda m: envmap.convert(m, to="cube", size=-2),
    lambda m: envmap.convert(m, to="cube", rotate=(0, 0, 0), matrix=np.eye(3)),
    lambda m: envmap.convert(m, to="cube", matrix=2 * np.eye(3)),
    lambda m: envmap.convert(m, to="latlong", size=31),  # a lat-long width is even
    lambda m: envmap.convert(m, to="sphere", layout="hcross"),
    lambda m: envmap.write(m, "x.exr", compression="zap"),
    lambda m: envmap.EnvMap.from_array(np.zeros((5, 8, 8, 3), np.float32), "cube"),
    lambda m: envmap.EnvMap.from_array(np.zeros((1, 8, 8, 3), np.float32), "latlong"),
])
def test_usage_errors(forest, call):
    with pytest.raises(envmap.UsageError):
        call(envmap.read(forest))


def test_nan_policy_error_is_numeric():
    arr = np.ones((1, 8, 16, 3), np.float32)
    arr[0, 3, 5, 1] = math.nan
    m = envmap.EnvMap.from_array(arr, "latlong")
    with pytest.raises(envmap.NumericError) as e:
        envmap.convert(m, to="cube", size=4, nan="error")
    assert e.value.kind == "numeric"
    repaired = envmap.convert(m, to="cube", size=4, nan="repair")
    assert np.all(np.isfinite(repaired.pixels))


def test_unwritable_output_is_an_output_error(tmp_path, forest):
    with pytest.raises(envmap.OutputError) as e:
        envmap.write(envmap.read(forest), str(tmp_path / "no" / "such" / "dir.exr"))
    assert e.value.kind == "output"


def test_hierarchy():
    for cls, kind in [(envmap.UsageError, "usage"), (envmap.InputError, "input"), (envmap.OutputError, "output"),
                      (envmap.UnsupportedError, "unsupported"), (envmap.NumericError, "numeric"),
                      (envmap.InternalError, "internal")]:
        assert issubclass(cls, envmap.Error) and cls(f"x", kind).kind == kind
    assert issubclass(envmap.CancelledError, envmap.OutputError)
