"""Ticker: progress(done, total) after each finished piece of work."""

from repertoire.evaluation.progress import Ticker


def test_ticker_reports_each_piece_and_counts_without_a_callback():
    seen = []
    tick = Ticker(3, lambda done, total: seen.append((done, total)))
    tick()
    tick()
    assert seen == [(1, 3), (2, 3)]
    quiet = Ticker(2)
    quiet()
    assert quiet.done == 1
