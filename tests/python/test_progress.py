# The progress callback: called with the fraction done, False cancels, an exception it raises
# is raised; it runs with the GIL although the work runs without it.
import threading

import numpy as np
import pytest

import envmap


@pytest.fixture(scope="module")
def src(forest):
    return envmap.read(forest)


def test_fractions_rise_to_one(src):
    seen = []
    envmap.convert(src, to="cube", size=64, progress=seen.append)  # append returns None: continue
    assert seen, "the callback was never called"
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)


def test_false_cancels(src):
    calls = []

    def stop(fraction):
        calls.append(fraction)
        return False

    with pytest.raises(envmap.CancelledError) as e:
        envmap.convert(src, to="cube", size=64, progress=stop)
    assert e.value.kind == "output"
    assert len(calls) == 1


def test_true_continues(src):
    a = envmap.convert(src, to="sphere", size=32, progress=lambda f: True)
    b = envmap.convert(src, to="sphere", size=32)
    assert np.asarray(a).tobytes() == np.asarray(b).tobytes()


def test_exception_in_callback_is_raised(src):
    class Stop(Exception):
        pass

    def boom(fraction):
        raise Stop(fraction)

    with pytest.raises(Stop):
        envmap.convert(src, to="cube", size=64, progress=boom)


def test_not_callable_is_a_usage_error(src):
    with pytest.raises(envmap.UsageError):
        envmap.convert(src, to="cube", progress=3)


def test_callbacks_from_concurrent_conversions(src):
    # Two conversions in Python threads at once (each releases the GIL while it works); both
    # callbacks run and both results are right.
    results, counts = {}, {"a": 0, "b": 0}

    def work(key):
        def count(f):
            counts[key] += 1
        results[key] = envmap.convert(src, to="paraboloid", size=48, filter="area", threads=1, progress=count)

    threads = [threading.Thread(target=work, args=(k,)) for k in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert counts["a"] > 0 and counts["b"] > 0
    assert np.asarray(results["a"]).tobytes() == np.asarray(results["b"]).tobytes()
