"""Cable–cable interference of a batch, the core against a vectorised NumPy implementation of
the same segment distances (pytest-benchmark; off by default, ``--benchmark-enable`` times it).
Both must give the same answer on the same poses, with free and interfering ones among them."""

import numpy as np
import pytest

from cdpr import presets
from cdpr.bench.interference import bench_poses, numpy_min_span_distance, numpy_spans

ROBOT = presets.example_6dof()
POSES = bench_poses(ROBOT, 200_000)
FRAME, PLATFORM = numpy_spans(ROBOT, POSES[:20_000])
MARGIN = 0.1
ALLOWED = np.full((8, 8), MARGIN)


def test_the_reference_agrees_and_is_not_vacuous():
    free = numpy_min_span_distance(FRAME, PLATFORM, ALLOWED) >= 0
    core = ROBOT.clearance(POSES[:20_000], margin=MARGIN)
    np.testing.assert_array_equal(ROBOT.interference_free(POSES[:20_000], margin=MARGIN), free)
    np.testing.assert_allclose(core, numpy_min_span_distance(FRAME, PLATFORM, ALLOWED), atol=1e-12)
    assert free.any() and not free.all()


@pytest.mark.benchmark(group="interference-batch")
@pytest.mark.parametrize("margin", [MARGIN, 0.0], ids=["mixed", "all_free"])
def test_core_batch(benchmark, margin):
    """``mixed``: a pose that interferes stops at its first pair; ``all_free`` (margin 0, no
    diameters): every pair of every pose is measured, the hard case."""
    out = benchmark(lambda: ROBOT.interference_free(POSES, margin=margin))
    assert out.shape == (len(POSES),)
    assert out.all() == (margin == 0.0)


@pytest.mark.benchmark(group="interference-batch")
def test_numpy_batch(benchmark):
    out = benchmark(numpy_min_span_distance, FRAME, PLATFORM, ALLOWED)
    assert out.shape == (len(FRAME),)
