"""Feature selection by a decision tree, as a scikit-learn selector (the paper's C4.5 step).

>>> TreeSelection(random_state=0).fit(X, y).get_support()     # the columns kept
>>> make_pipeline(TreeSelection(), StandardScaler(), SVC())      # the recognizer's pipeline
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.validation import check_is_fitted, validate_data


class TreeSelection(SelectorMixin, BaseEstimator):
    """Feature selection by a decision tree: keep the columns the tree finds important.

    The paper selects features with a C4.5 decision tree; this grows scikit-learn's CART with
    entropy splits (C4.5's information gain) and keeps the columns whose importance exceeds
    ``min_importance`` (0: every column the tree splits on). When none does, the most important
    column is kept, so the SVM always has one. ``select=False`` keeps every column (the tree is
    still grown, for its importances).
    """

    def __init__(
        self,
        min_importance: float = 0.0,
        min_samples_leaf: int = 5,
        select: bool = True,
        random_state: int | None = None,
    ) -> None:
        self.min_importance = min_importance  # keep columns whose importance exceeds it
        self.min_samples_leaf = min_samples_leaf  # tree leaves hold at least this many rows
        self.select = select  # False: keep every column
        self.random_state = random_state

    def fit(self, X: np.ndarray, y: np.ndarray) -> TreeSelection:
        """Grow the tree on (X, y) and choose the columns."""
        from sklearn.tree import DecisionTreeClassifier

        X, y = validate_data(self, X, y)
        self.tree_ = DecisionTreeClassifier(
            criterion="entropy",
            min_samples_leaf=self.min_samples_leaf,
            random_state=self.random_state,
        ).fit(X, y)
        importances = self.tree_.feature_importances_
        if self.select:
            support = importances > self.min_importance
            if not support.any():
                support[np.argmax(importances)] = True
        else:
            support = np.ones(len(importances), dtype=bool)
        self.support_ = support
        return self

    @property
    def feature_importances_(self) -> np.ndarray:
        """The tree's (normalised, impurity-decrease) importance of every input column."""
        check_is_fitted(self)
        return self.tree_.feature_importances_

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self)
        return self.support_
