"""The context classifiers G_{p,c}: sklearn SVMs on one context's observations.

Two ways to fit the same classifier: :func:`fit_predict` on raw features (the plain
reference), and :class:`KernelCache`, which computes a context's kernel matrix once and
fits every training subset on its rows (``kernel='precomputed'``): the same SVM at a
fraction of the cost when thousands of subsets of the same observations are fitted."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.distance import cdist
from sklearn.svm import SVC, _libsvm

_libsvm.set_verbosity_wrap(0)


@dataclass(frozen=True)
class ClassifierSpec:
    """SVC hyperparameters (METHOD.md: linear for Exp 2, RBF for Exp 1, C = 1, no scaling)."""

    kernel: str = "linear"
    C: float = 1.0
    gamma: str | float = "scale"

    @classmethod
    def from_params(cls, params: dict) -> ClassifierSpec:
        spec = cls(kernel=params.get("kernel", "linear"), C=float(params.get("C", 1.0)), gamma=params.get("gamma", "scale"))
        if spec.kernel not in ("linear", "rbf"):
            raise ValueError(f"classifier kernel must be 'linear' or 'rbf', got {spec.kernel!r}")
        return spec


def _constant(y_train: np.ndarray, n: int) -> np.ndarray | None:
    """A training set with one class only predicts that class (an SVM cannot be fitted)."""
    if len(y_train) and (y_train == y_train[0]).all():
        return np.full(n, y_train[0], dtype=np.int8)
    return None


def fit_predict(spec: ClassifierSpec, X_train: np.ndarray, y_train: np.ndarray, X_test: np.ndarray) -> np.ndarray:
    """Train G on raw features and predict +-1 for each test observation."""
    constant = _constant(y_train, len(X_test))
    if constant is not None:
        return constant
    model = SVC(kernel=spec.kernel, C=spec.C, gamma=spec.gamma)
    return model.fit(X_train, y_train).predict(X_test).astype(np.int8)


class KernelCache:
    """One context's observations with their kernel matrix, for fitting many subsets."""

    def __init__(self, spec: ClassifierSpec, X: np.ndarray):
        self.spec = spec
        self.X = X
        if spec.kernel == "linear":
            self.gram = X @ X.T
        else:
            self.sqdist = cdist(X, X, "sqeuclidean")

    def _gamma(self, train: np.ndarray) -> float:
        if self.spec.gamma == "scale":
            Xt = self.X[train]
            variance = Xt.var()
            return 1.0 / (Xt.shape[1] * variance) if variance > 0 else 1.0
        if self.spec.gamma == "auto":
            return 1.0 / self.X.shape[1]
        return float(self.spec.gamma)

    def fit_predict(self, train: np.ndarray, y_train: np.ndarray, test: np.ndarray) -> np.ndarray:
        """Fit on rows ``train`` and predict rows ``test`` (row indices into X)."""
        constant = _constant(y_train, len(test))
        if constant is not None:
            return constant
        # take(rows).take(columns): the same entries as np.ix_, without its overhead.
        if self.spec.kernel == "linear":
            columns = self.gram.take(train, axis=1)
            k_train, k_test = columns.take(train, axis=0), columns.take(test, axis=0)
        else:
            gamma = self._gamma(train)
            columns = self.sqdist.take(train, axis=1)
            k_train = np.exp(-gamma * columns.take(train, axis=0))
            k_test = np.exp(-gamma * columns.take(test, axis=0))
        return _precomputed_fit_predict(k_train, y_train, k_test, self.spec.C)


def _precomputed_fit_predict(k_train: np.ndarray, y_train: np.ndarray, k_test: np.ndarray, C: float) -> np.ndarray:
    """``SVC(kernel='precomputed', C=C).fit(k_train, y).predict(k_test)`` through the libsvm
    binding sklearn itself calls. SVC's input validation costs five times the fit on these
    70-observation problems; tests/test_classifiers.py checks the two agree.

    As in SVC, the classes are passed as indices 0 (-1) and 1 (+1); libsvm's decision
    value is positive for class 0, and a decision value of exactly 0 predicts class 1."""
    labels = (y_train > 0).astype(np.float64)
    support, _, _, dual_coef, intercept, *_ = _libsvm.fit(
        np.ascontiguousarray(k_train), labels, svm_type=0, kernel="precomputed", C=C, cache_size=200.0
    )
    decision = k_test[:, support] @ dual_coef[0] + intercept[0]
    return np.where(decision <= 0, 1, -1).astype(np.int8)
