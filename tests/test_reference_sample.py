"""Reference samples: foot placements from the stored quaternions, waist rate by finite difference."""

import numpy as np
import pinocchio as pin

from control.reference_sample import ReferenceReader
from tests.controller_fixtures import standing_case


def test_feet_and_waist_rate():
    robot, reference, _ = standing_case()
    axis = np.array([0.0, 0.0, 0.3])  # rad/s about z
    for i in range(reference.sample_count):
        rotation = pin.exp3(axis * reference.time[i])
        reference.channels["waist_orientation"][i] = pin.Quaternion(rotation).coeffs()
    reader = ReferenceReader(reference)
    sample = reader.sample(10)
    np.testing.assert_allclose(sample.waist_angular_velocity, axis, atol=1e-9)
    np.testing.assert_allclose(sample.feet["left"].placement.translation, reference.left_position[10])
    assert sample.feet["left"].in_contact and sample.feet["right"].in_contact
    assert reader.sample(10**6).index == reference.sample_count - 1  # clamped past the end
