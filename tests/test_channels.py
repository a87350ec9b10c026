"""Where nu and ny come from: the readings of a weight's shape, the counts of settings, and
the words of a mismatch (the messages themselves are checked in tests/test_bad_inputs.py)."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.channels import model_needs, output_source, weight_channels


@pytest.mark.parametrize("W, H, want", [
    (1.0, 10, None),                       # a scalar fits any count
    ([1.0, 2.0], 10, {2}),                 # per channel
    ([1.0, 2.0], 2, {1, 2}),               # the diagonal over Hu = 2 of one channel, or per channel
    (np.ones(20), 10, {2, 20}),            # stacked for 2, or per channel for 20
    (np.eye(3), 3, {1, 3}),
    (np.ones((2, 3)), 3, set()),           # no form
])
def test_weight_channels_are_the_counts_stacked_weight_accepts(W, H, want):
    got = weight_channels(W, H)
    assert got == want
    for c in (1, 2, 3, 5, 20):
        if got is None or c in got:
            assert nt.settings.stacked_weight(W, c, H, "W").shape == (c * H, c * H)
        else:
            with pytest.raises(ValueError):
                nt.settings.stacked_weight(W, c, H, "W")


def test_channel_count_says_where_the_count_comes_from():
    s = nt.MPCSettings(Hp=4, Hu=2, Q=[1.0, 2.0, 3.0], u_min=[0.0, 0.0], du_max=0.5)
    assert (s.nu, s.channels_from("nu")) == (2, "u_min has 2 entries")
    assert s.ny == 3 and s.channels_from("ny").startswith("Q has 3 entries (one weight per output")
    t = nt.MPCSettings(Hp=2, Hu=2, R=[1.0, 2.0])
    assert (t.nu, t.channels_from("nu")) == (1, None)        # open: the diagonal over Hu, or 2 inputs


def test_the_model_side_names_b_and_c_as_they_were_given():
    assert model_needs("nu", 2, 3) == "for 2 inputs b(x) must return shape (3, 2)"
    assert model_needs("nu", 1, 3, "B") == "for one input B must have shape (3,)"
    assert model_needs("ny", 2, 3) == "for 2 outputs C must have shape (2, 3)"
    assert output_source(np.eye(3)[:2]) == "C has shape (2, 3)" and output_source(np.ones(3)) == "C has 3 entries"
