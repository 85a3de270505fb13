"""Gap filling and the numpy Butterworth, held against scipy.signal (the reference)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from arms_animation.core import filters
from arms_animation.core.errors import ArmsAnimationError


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 40.0), st.sampled_from([50.0, 100.0, 120.0, 1000.0]),
       st.sampled_from([2, 4, 6]))
def test_design_is_scipys_butter(cutoff, rate, order):
    if cutoff >= rate / 2:
        return
    ours = filters.butterworth(cutoff, rate, order)
    theirs = signal.butter(order, cutoff, fs=rate, output="sos")
    w, h_ours = signal.sosfreqz(ours, worN=512, fs=rate)
    _, h_theirs = signal.sosfreqz(theirs, worN=512, fs=rate)
    assert np.allclose(h_ours, h_theirs, atol=1e-9)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 700), st.floats(1.0, 20.0),
       st.sampled_from([60.0, 100.0, 250.0]))
def test_zero_lag_filter_is_scipys_sosfiltfilt(seed, frames, cutoff, rate):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(size=(frames, 5, 3)), axis=0)
    ours = filters.lowpass(x, cutoff, rate)
    sos = signal.butter(4, cutoff, fs=rate, output="sos")
    theirs = signal.sosfiltfilt(sos, x, axis=0, padlen=min(15, frames - 1))
    assert np.allclose(ours, theirs, atol=1e-8 * (1 + np.abs(x).max()))


def test_each_run_between_gaps_is_filtered_on_its_own():
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    x[100:110, 0] = np.nan
    ours = filters.lowpass(x, 6.0, 100.0)
    sos = signal.butter(4, 6.0, fs=100.0, output="sos")
    assert np.isnan(ours[100:110, 0]).all()
    assert np.allclose(ours[:100, 0], signal.sosfiltfilt(sos, x[:100, 0]))
    assert np.allclose(ours[110:, 0], signal.sosfiltfilt(sos, x[110:, 0]))
    assert np.allclose(ours[:, 1], signal.sosfiltfilt(sos, x[:, 1]))


def test_a_steady_signal_passes_unchanged_and_noise_is_cut():
    t = np.arange(1000) / 100.0
    slow = np.sin(2 * np.pi * 0.5 * t)
    noisy = slow + 0.2 * np.sin(2 * np.pi * 30 * t)
    out = filters.lowpass(noisy, 6.0, 100.0)
    assert np.max(np.abs(out - slow)[50:-50]) < 0.01  # the edges keep a short transient
    assert np.allclose(filters.lowpass(np.full(50, 3.0), 6.0, 100.0), 3.0)


@pytest.mark.parametrize("cutoff", [0.0, -1.0, 50.0, 80.0, float("nan")])
def test_a_cutoff_beyond_nyquist_is_refused(cutoff):
    with pytest.raises(ArmsAnimationError, match="cut-off") as error:
        filters.lowpass(np.zeros(20), cutoff, 100.0)
    assert error.value.option == "lowpass"


def test_short_gaps_are_interpolated_long_ones_and_edges_kept():
    x = np.arange(20, dtype=float)[:, None] * np.array([1.0, -2.0])
    gappy = x.copy()
    gappy[0:2] = np.nan  # an edge: never filled
    gappy[5:8, 0] = np.nan  # 3 frames
    gappy[10:15, 1] = np.nan  # 5 frames
    filled, count = filters.fill_gaps(gappy, 3)
    assert np.allclose(filled[5:8, 0], x[5:8, 0])
    assert np.isnan(filled[10:15, 1]).all() and np.isnan(filled[0:2]).all()
    assert count == 3
    filled, count = filters.fill_gaps(gappy, 5)
    assert np.allclose(filled[2:], x[2:]) and count == 8
    assert np.isnan(filters.fill_gaps(gappy, 0)[0][5, 0])
