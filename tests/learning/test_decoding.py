"""DiagramDecoder: transitions and durations learned from labels, Viterbi decoding, rate, IO."""

import io
import itertools

import numpy as np
import pyarrow as pa
import pytest
from sklearn.base import BaseEstimator

from repertoire.demonstration.dataset import FORMAT, Demonstration
from repertoire.errors import ModelError, NotFittedError, ParameterError
from repertoire.learning.decoding import DiagramDecoder, learn_decoding

CLASSES = ["stand-still", "reach", "push", "pull"]
TASK = ["stand-still", "reach", "push", "pull", "stand-still"]


def labelled(order, seconds, rate):
    """Per-sample labels and times of behaviors ``order`` lasting ``seconds`` each, at ``rate``."""
    y = np.concatenate([[c] * int(np.rint(d * rate)) for c, d in zip(order, seconds, strict=True)])
    return y, np.arange(len(y)) / rate


def training(n=8, rate=50.0, seed=0):
    rng = np.random.default_rng(seed)
    pairs = [labelled(TASK, rng.uniform([1, 3, 4, 3, 1], [2, 5, 6, 5, 2]), rate) for _ in range(n)]
    return [y for y, _ in pairs], [t for _, t in pairs]


def noisy_log_proba(y, classes, rng, signal=1.2, noise=1.5):
    """Log-probabilities whose argmax is right for only part of the samples (flicker)."""
    codes = np.array([classes.index(v) for v in y])
    z = rng.normal(0.0, noise, (len(y), len(classes)))
    z[np.arange(len(y)), codes] += signal
    return z - np.log(np.exp(z).sum(axis=1, keepdims=True))


def boundaries(labels, t):
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    return [(str(labels[i - 1]), str(labels[i]), float(t[i])) for i in change]


def sequence(labels):
    return [str(labels[0])] + [str(b) for _, b, _ in boundaries(labels, np.arange(len(labels)))]


@pytest.fixture(scope="module")
def decoder():
    labels, times = training()
    return DiagramDecoder().fit(labels, times, CLASSES)


def test_fit_learns_the_diagram_edges_starts_and_durations(decoder):
    trans = np.exp(decoder.log_trans_)
    k = {c: i for i, c in enumerate(CLASSES)}
    assert trans[k["reach"], k["push"]] > 0.99  # always followed in training
    assert trans[k["push"], k["reach"]] == pytest.approx(1e-3)  # never seen: the floor
    assert np.exp(decoder.log_start_[k["stand-still"]]) > 0.99
    # push lasts 4-6 s: the log-normal's median is in that range, in seconds
    assert 4.0 < np.exp(decoder.duration_mu_[k["push"]]) < 6.0
    assert decoder.segment_counts_[k["stand-still"]] == 16  # two per demonstration


def test_decoding_removes_flicker_and_finds_the_sequence(decoder):
    rng = np.random.default_rng(1)
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 50.0)
    log_p = noisy_log_proba(y, CLASSES, rng)
    raw = np.asarray(CLASSES)[np.argmax(log_p, axis=1)]
    final = decoder.decode(log_p, t)
    assert np.mean(raw == y) < 0.6  # the per-sample labels flicker
    assert sequence(final) == TASK
    assert np.mean(final == y) > 0.97
    for (a, b, found), (_, _, true) in zip(boundaries(final, t), boundaries(y, t), strict=True):
        assert abs(found - true) < 0.3, (a, b)


def test_a_transition_never_seen_is_penalised_but_possible(decoder):
    rng = np.random.default_rng(2)
    order = ["stand-still", "push", "reach", "pull", "stand-still"]  # push -> reach never seen
    y, t = labelled(order, [1.5, 5, 4, 4, 1.5], 50.0)
    final = decoder.decode(noisy_log_proba(y, CLASSES, rng, signal=2.0), t)
    assert sequence(final) == order


def test_durations_outvote_a_short_burst_of_wrong_evidence(decoder):
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 50.0)
    log_p = np.log(np.where(np.asarray(CLASSES)[None] == y[:, None], 0.7, 0.1))
    burst = slice(int(5.0 * 50), int(5.0 * 50) + 6)  # 0.12 s of confident 'pull' inside push
    log_p[burst] = np.log([0.05, 0.05, 0.1, 0.8])
    final = decoder.decode(log_p, t)
    assert sequence(final) == TASK


def test_the_same_demonstration_at_50_and_400_hz_decodes_to_the_same_segments(decoder):
    rng = np.random.default_rng(3)
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 50.0)
    log_p = noisy_log_proba(y, CLASSES, rng)
    coarse = boundaries(decoder.decode(log_p, t), t)
    # every 50 Hz sample held for its 20 ms: the very same segments
    t8 = np.arange(8 * len(t)) / 400.0
    held = boundaries(decoder.decode(np.repeat(log_p, 8, axis=0), t8), t8)
    assert held == coarse
    # linearly resampled: the same sequence, boundaries within two 20 ms bins
    fine = np.arange(0.0, t[-1] + 1e-9, 1 / 400.0)
    fine_p = np.stack([np.interp(fine, t, log_p[:, c]) for c in range(len(CLASSES))], axis=1)
    resampled = boundaries(decoder.decode(fine_p, fine), fine)
    assert [(a, b) for a, b, _ in resampled] == [(a, b) for a, b, _ in coarse]
    assert max(abs(x[2] - y_[2]) for x, y_ in zip(resampled, coarse, strict=True)) <= 0.04 + 1e-9


def test_training_at_another_rate_learns_the_same_durations():
    at_50 = DiagramDecoder().fit(*training(rate=50.0), CLASSES)
    at_200 = DiagramDecoder().fit(*training(rate=200.0), CLASSES)
    np.testing.assert_allclose(at_50.duration_mu_, at_200.duration_mu_, atol=0.01)
    np.testing.assert_allclose(at_50.log_trans_, at_200.log_trans_)


def test_a_stay_longer_than_the_longest_piece_is_one_behavior():
    labels, times = training()
    decoder = DiagramDecoder(max_duration=4.0).fit(labels, times, CLASSES)
    y, t = labelled(TASK, [1.5, 4, 7, 4, 1.5], 50.0)  # push: 7 s in pieces of at most 4 s
    log_p = np.log(np.where(np.asarray(CLASSES)[None] == y[:, None], 0.7, 0.1))
    final = decoder.decode(log_p, t)
    assert sequence(final) == TASK
    assert np.mean(final == y) > 0.99


def test_a_behavior_seen_in_one_segment_gets_a_floored_duration_spread():
    y1, t1 = labelled(["a", "b", "a"], [2, 3, 2], 50.0)
    y2, t2 = labelled(["a", "c", "a"], [2, 3.0, 2], 50.0)
    decoder = DiagramDecoder(min_log_sd=0.4).fit([y1, y2], [t1, t2], ["a", "b", "c", "d"])
    assert np.all(decoder.duration_sigma_ >= 0.4)
    assert decoder.segment_counts_.tolist() == [4, 1, 1, 0]
    assert np.all(np.isfinite(decoder.log_prior_))  # 'd' never seen: the smallest share


def test_segments_much_shorter_than_any_seen_are_impossible(decoder):
    labels, times = training()
    k = CLASSES.index("push")
    shortest = min(np.sum(y == "push") / 50.0 for y in labels)  # one push segment per demonstration
    assert decoder.min_bins_[k] * decoder.resolution <= 0.5 * shortest + 1e-9
    lowest = decoder.log_duration(np.arange(1, decoder.min_bins_[k] + 1))[:, k]
    assert np.all(np.isneginf(lowest[:-1])) and np.isfinite(lowest[-1])
    loose = DiagramDecoder(shortest_fraction=0.0).fit(labels, times, CLASSES)
    assert np.all(loose.min_bins_ == 1)


def test_a_recording_shorter_than_every_minimum_still_decodes(decoder, caplog):
    t = np.arange(10) / 50.0  # 0.2 s: shorter than any behavior's shortest segment
    log_p = np.log(np.tile([0.01, 0.97, 0.01, 0.01], (10, 1)))
    # one segment of the behavior that starts every demonstration and lasts least
    assert decoder.decode(log_p, t).tolist() == ["stand-still"] * 10
    assert "too short for the duration minimum" in caplog.text


def test_irregular_sampling_weighs_each_sample_by_its_time(decoder):
    rng = np.random.default_rng(4)
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 100.0)
    keep = np.sort(rng.choice(len(t), len(t) // 2, replace=False))  # dropped samples
    log_p = np.log(np.where(np.asarray(CLASSES)[None] == y[:, None], 0.6, 0.4 / 3))
    final = decoder.decode(log_p[keep], t[keep])
    assert sequence(final) == TASK


def test_arrays_round_trip_through_an_npz_without_pickle(decoder):
    buffer = io.BytesIO()
    np.savez(buffer, **decoder.to_arrays())
    buffer.seek(0)
    with np.load(buffer, allow_pickle=False) as data:
        loaded = DiagramDecoder.from_arrays(dict(data))
    assert loaded.get_params() == decoder.get_params()
    rng = np.random.default_rng(5)
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 50.0)
    log_p = noisy_log_proba(y, CLASSES, rng)
    np.testing.assert_array_equal(loaded.decode(log_p, t), decoder.decode(log_p, t))


def test_bad_arrays_raise_a_model_error_naming_the_part(decoder):
    arrays = decoder.to_arrays()
    with pytest.raises(ModelError, match="log_trans"):
        DiagramDecoder.from_arrays({k: v for k, v in arrays.items() if k != "log_trans"})
    with pytest.raises(ModelError, match="duration_mu"):
        DiagramDecoder.from_arrays({**arrays, "duration_mu": np.zeros(2)})
    with pytest.raises(ModelError, match="evidence_time"):
        DiagramDecoder.from_arrays({**arrays, "evidence_time": np.array(-1.0)})


def test_bad_input_raises_one_line_errors(decoder):
    y, t = labelled(TASK, [1, 1, 1, 1, 1], 50.0)
    log_p = np.log(np.full((len(y), len(CLASSES)), 0.25))
    with pytest.raises(ParameterError, match="evidence_time"):
        DiagramDecoder(evidence_time=0).fit([y], [t], CLASSES)
    with pytest.raises(ParameterError, match="transition_floor"):
        DiagramDecoder(transition_floor=0.9).fit([y], [t], CLASSES)
    with pytest.raises(ParameterError, match="not among the classes"):
        DiagramDecoder().fit([y], [t], ["a", "b"])
    with pytest.raises(ParameterError, match="one per sample"):
        DiagramDecoder().fit([y], [t[:-1]], CLASSES)
    with pytest.raises(ParameterError, match=r"\(T, 4\)"):
        decoder.decode(log_p[:, :3], t)
    with pytest.raises(ParameterError, match="not increasing at sample 3"):
        decoder.decode(log_p, np.r_[t[:3], t[2], t[4:]])
    with pytest.raises(ParameterError, match="NaN"):
        decoder.decode(np.full_like(log_p, np.nan), t)
    with pytest.raises(NotFittedError, match="fit"):
        DiagramDecoder().decode(log_p, t)


class Oracle(BaseEstimator):
    """A stand-in recognizer whose scores are a noisy version of the demonstrated labels."""

    def __init__(self, C=None):
        self.C = C

    def fit(self, demos):
        self.labels_, self.params_ = ["a", "b"], {"C": 1.0}
        return self

    def decision_function(self, demo):
        truth = np.asarray(demo.column("label")).astype(str)
        noise = np.random.default_rng(len(demo)).normal(0.0, 0.5, (len(demo), 2))
        return np.stack([truth == "a", truth == "b"], axis=1) * 2.0 - 1.0 + noise


def test_learn_decoding_calibrates_out_of_fold_and_fits_the_diagram():
    demos = []
    for k in range(4):
        y, t = labelled(["a", "b", "a"], [1.0 + 0.1 * k, 2.0, 1.0], 50.0)
        demos.append(Demonstration(pa.table({"t": t, "label": y}), {"format": FORMAT}))
    model = Oracle().fit(demos)
    calibrator, decoder = learn_decoding(model, demos, folds=2, transition_floor=1e-2)
    assert calibrator.classes_ == decoder.classes_ == ["a", "b"]
    assert decoder.transition_floor == 1e-2
    assert np.exp(decoder.log_trans_[0, 1]) > 0.9  # a -> b, seen in every demonstration
    y, t = labelled(["a", "b", "a"], [1.0, 2.0, 1.0], 50.0)
    test = Demonstration(pa.table({"t": t, "label": y}), {"format": FORMAT})
    final = decoder.decode(calibrator.predict_log_proba(model.decision_function(test)), t)
    assert sequence(final) == ["a", "b", "a"]


def test_a_finer_bin_finds_the_same_segments():
    labels, times = training()
    rng = np.random.default_rng(6)
    y, t = labelled(TASK, [1.5, 4, 5, 4, 1.5], 100.0)
    log_p = noisy_log_proba(y, CLASSES, rng)
    found = [
        boundaries(DiagramDecoder(resolution=h).fit(labels, times, CLASSES).decode(log_p, t), t)
        for h in (0.02, 0.01, 0.005)
    ]
    # the same sequence; boundaries move within the flat stretches of the noisy evidence, and
    # settle as the bins shrink (a segment's cost is a density over seconds, not per bin)
    assert len({tuple((a, b) for a, b, _ in f) for f in found}) == 1
    shift = [
        max(abs(x[2] - z[2]) for x, z in zip(f, g, strict=True))
        for f, g in itertools.pairwise(found)
    ]
    assert shift[0] <= 0.1 and shift[1] <= 0.02 + 1e-9
