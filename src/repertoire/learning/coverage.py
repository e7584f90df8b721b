"""Vote coverage: the directions a context's votes were demonstrated in, as one cone each.

Weights fitted on a context's rows know only the vote directions those rows showed, and the
same set of active primitives can come up where its votes point elsewhere (a wall spring that
pulled sideways all through a corridor points ahead at a junction's far wall). So the learned
policy keeps, per context and active primitive, the cone of its demonstrated votes, and fuses
a row whose vote leaves its cone by more than ``COVERAGE_MARGIN`` with the default weights
(``FusionPolicy.coverage``). The measurements behind the defaults are in
``docs/fusion-estimation.md``.

    >>> import numpy as np
    >>> from repertoire.learning.coverage import vote_cones
    >>> bearings = np.radians([150.0, 160.0, 170.0])
    >>> votes = np.stack((np.cos(bearings), np.sin(bearings)), axis=-1)[:, None]   # (R, 1, 2)
    >>> {k: np.degrees(v).round(1) for k, v in vote_cones(votes, {"avoid"}, ["avoid"]).items()}
    {'avoid': array([160.,  10.])}
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence

import numpy as np

COVERAGE_MARGIN = math.radians(20.0)  # [rad] the estimator's default, as measured (the doc)
COVERAGE_SKIP = ("attract",)  # contexts with these active get no cones (the doc says why)
_NO_DIRECTION = 1e-12  # votes shorter than this have no bearing


def vote_cones(
    votes: np.ndarray, context: Collection[str], names: Sequence[str]
) -> dict[str, tuple[float, float]]:
    """Per active primitive of ``context``, the cone (centre bearing, half width) [rad] of its
    votes (R, N, 2), columns in the order of ``names``: the circular mean of the bearings, and
    the largest bearing off it. Votes without a direction (a slack spring) are left out; so is a
    primitive with none."""
    cones = {}
    for k, name in enumerate(names):
        if name not in context:
            continue
        vote = votes[:, k]
        vote = vote[np.hypot(vote[:, 0], vote[:, 1]) > _NO_DIRECTION]
        if not len(vote):
            continue
        bearing = np.arctan2(vote[:, 1], vote[:, 0])
        centre = math.atan2(float(np.sin(bearing).sum()), float(np.cos(bearing).sum()))
        off = np.abs(np.angle(np.exp(1j * (bearing - centre))))
        cones[name] = (centre, float(off.max()))
    return cones
