"""The fast cross product equals numpy's to the bit, for single vectors and broadcast arrays."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from spacecraft_sim.vec3 import cross

finite = st.floats(-1e12, 1e12, allow_nan=False)


@given(st.lists(finite, min_size=6, max_size=6))
def test_cross_is_numpys_to_the_bit(v):
    a, b = np.array(v[:3]), np.array(v[3:])
    assert np.array_equal(cross(a, b), np.cross(a, b))


def test_cross_is_right_handed_and_broadcasts():
    assert np.array_equal(cross([1.0, 0, 0], [0, 1.0, 0]), [0, 0, 1.0])
    a = np.random.default_rng(0).normal(size=(5, 3))
    assert np.array_equal(cross(a, [0.0, 0.0, 1.0]), np.cross(a, [0.0, 0.0, 1.0]))
