"""The context classifiers G_{p,c}: sklearn models on one context's observations.

Two ways to fit the same classifier: :func:`fit_predict` on raw features (the plain
reference, an sklearn Pipeline: optional StandardScaler, then SVC or LogisticRegression),
and :class:`KernelCache`, which computes a context's kernel matrix once and fits every
training subset on its rows (``kernel='precomputed'``): the same SVM at a fraction of the
cost when thousands of subsets of the same observations are fitted.

Options (``conf/classifier/*.yaml``, docs/results.md, "Exp 2 classifier study"):

- ``model``: ``svc`` (default) or ``logreg`` (LogisticRegression, lbfgs, L2).
- ``kernel``: ``linear`` or ``rbf`` (SVC only); ``gamma``: ``scale``, ``auto`` or a number.
- ``C``: the regularisation constant (> 0).
- ``scale``: ``none`` (default, the paper's) or ``standard``: a StandardScaler fitted on
  each training fold's observations only (inside the Pipeline; no leakage). The fast path
  fits the same StandardScaler on the training rows of each fit and builds the kernel of
  the scaled rows.
- ``class_weight``: null or ``balanced`` (sklearn's).
- ``combine``: how the context decisions are combined (:mod:`guided_exploration.method.decision`):
  ``eq1`` (default, Eq. 1), ``power`` (w^p), ``threshold`` (w if w >= t, else 0) or
  ``top`` (only the m heaviest contexts); ``combine_param`` holds p, t or m.

LogisticRegression cannot use a precomputed kernel: :class:`KernelCache` fits its
Pipeline on the rows (the reference itself, slower)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields

import numpy as np

from guided_exploration.common.arrays import distinct_rows
from guided_exploration.common.errors import DataError

MODELS = ("svc", "logreg")
KERNELS = ("linear", "rbf")
SCALES = ("none", "standard")
CLASS_WEIGHTS = (None, "balanced")
COMBINES = ("eq1", "power", "threshold", "top")


@functools.cache
def _libsvm():
    """sklearn's libsvm binding, its progress lines off (imported when a stage fits: sklearn
    takes a second to import, and a stage that only reads the spec needs none of it)."""
    from sklearn.svm import _libsvm

    _libsvm.set_verbosity_wrap(0)
    return _libsvm


def _cdist(a: np.ndarray, b: np.ndarray, metric: str) -> np.ndarray:
    from scipy.spatial.distance import cdist

    return cdist(a, b, metric)


@dataclass(frozen=True)
class ClassifierSpec:
    """Classifier hyperparameters (docs/method.md: SVC, linear for Exp 2, RBF for Exp 1, C = 1,
    no scaling) and the combination of context decisions (Eq. 1 by default)."""

    kernel: str = "linear"
    C: float = 1.0
    gamma: str | float = "scale"
    model: str = "svc"
    scale: str = "none"
    class_weight: str | None = None
    combine: str = "eq1"
    combine_param: float | None = None

    @classmethod
    def from_params(cls, params: dict, where: str = "classifier") -> ClassifierSpec:
        """A spec from a config mapping; a bad key or value raises DataError naming it."""
        params = dict(params or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(params) - known)
        if unknown:
            raise DataError(
                "params.yaml", f"{where}.{unknown[0]}: unknown classifier key; known: {', '.join(sorted(known))}"
            )

        def choice(key, allowed, default):
            value = params.get(key, default)
            if value not in allowed:
                raise DataError("params.yaml", f"{where}.{key} must be one of {list(allowed)}, got {value!r}")
            return value

        model = choice("model", MODELS, "svc")
        kernel = choice("kernel", KERNELS, "linear")
        scale = choice("scale", SCALES, "none")
        class_weight = choice("class_weight", CLASS_WEIGHTS, None)
        combine = choice("combine", COMBINES, "eq1")
        C = params.get("C", 1.0)
        if isinstance(C, bool) or not isinstance(C, (int, float)) or not C > 0:
            raise DataError("params.yaml", f"{where}.C must be a number > 0, got {C!r}")
        gamma = params.get("gamma", "scale")
        if gamma not in ("scale", "auto") and (
            isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not gamma > 0
        ):
            raise DataError("params.yaml", f"{where}.gamma must be 'scale', 'auto' or a number > 0, got {gamma!r}")
        if model == "logreg" and kernel != "linear":
            raise DataError("params.yaml", f"{where}.kernel: logreg is linear, got kernel {kernel!r}")
        param = params.get("combine_param")
        if combine == "eq1":
            if param is not None:
                raise DataError("params.yaml", f"{where}.combine_param must be null with combine 'eq1', got {param!r}")
        elif (
            isinstance(param, bool)
            or not isinstance(param, (int, float))
            or param < 0
            or (combine == "top" and (param < 1 or param != int(param)))
        ):
            need = {
                "power": "a number >= 0 (the exponent p)",
                "threshold": "a number >= 0 (the threshold t)",
                "top": "an integer >= 1 (m)",
            }[combine]
            raise DataError(
                "params.yaml", f"{where}.combine_param must be {need} with combine {combine!r}, got {param!r}"
            )
        return cls(
            kernel=kernel,
            C=float(C),
            gamma=gamma if isinstance(gamma, str) else float(gamma),
            model=model,
            scale=scale,
            class_weight=class_weight,
            combine=combine,
            combine_param=None if param is None else float(param),
        )

    def estimator(self):
        """The final estimator of the Pipeline (unfitted)."""
        from sklearn.linear_model import LogisticRegression
        from sklearn.svm import SVC

        _libsvm()
        if self.model == "logreg":
            return LogisticRegression(C=self.C, class_weight=self.class_weight, max_iter=1000)
        return SVC(kernel=self.kernel, C=self.C, gamma=self.gamma, class_weight=self.class_weight)

    def pipeline(self):
        """The reference classifier (an sklearn Pipeline): [StandardScaler] + SVC / LogisticRegression."""
        from sklearn.pipeline import Pipeline
        from sklearn.preprocessing import StandardScaler

        steps = [("scale", StandardScaler())] if self.scale == "standard" else []
        return Pipeline([*steps, (self.model, self.estimator())])

    def label(self) -> str:
        """A short readable name: e.g. ``svc-linear C=1 std balanced · eq1`` (no '|', so it
        fits a markdown table cell as it is)."""
        model = "logreg" if self.model == "logreg" else f"svc-{self.kernel}"
        parts = [model, f"C={self.C:g}"]
        if self.scale != "none":
            parts.append("std")
        if self.class_weight:
            parts.append(self.class_weight)
        combine = self.combine if self.combine == "eq1" else f"{self.combine}={self.combine_param:g}"
        return " ".join(parts) + f" · {combine}"


def _constant(y_train: np.ndarray, n: int) -> np.ndarray | None:
    """A training set with one class only predicts that class (an SVM cannot be fitted)."""
    if len(y_train) and (y_train == y_train[0]).all():
        return np.full(n, y_train[0], dtype=np.int8)
    return None


def fit_predict(spec: ClassifierSpec, X_train: np.ndarray, y_train: np.ndarray, X_test: np.ndarray) -> np.ndarray:
    """Train G on raw features (the spec's Pipeline) and predict +-1 for each test observation."""
    constant = _constant(y_train, len(X_test))
    if constant is not None:
        return constant
    return spec.pipeline().fit(X_train, y_train).predict(X_test).astype(np.int8)


def _standard_scale(X_train: np.ndarray, X_test: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``StandardScaler().fit(X_train)`` applied to both, without its input validation:
    the same mean, variance (sklearn's two-pass formula), constant-feature rule and
    transform (tests/test_classifiers_study.py checks the predictions agree)."""
    from sklearn.preprocessing._data import _handle_zeros_in_scale, _is_constant_feature

    n = X_train.shape[0]
    mean = X_train.sum(axis=0) / n
    centred = X_train - mean
    correction = centred.sum(axis=0)
    var = ((centred**2).sum(axis=0) - correction**2 / n) / n
    scale = _handle_zeros_in_scale(np.sqrt(var), copy=False, constant_mask=_is_constant_feature(var, mean, n))
    return (X_train - mean) / scale, (X_test - mean) / scale


def _balanced(y_train: np.ndarray) -> np.ndarray:
    """sklearn's class_weight='balanced' for classes (-1, +1): n / (2 * count)."""
    counts = np.array([(y_train < 0).sum(), (y_train > 0).sum()], dtype=np.float64)
    return len(y_train) / (2 * counts)


@dataclass(frozen=True)
class Fold:
    """What one fit needs apart from the labels: the kernel rows (SVC) or the feature rows
    (LogisticRegression) of a training subset and its test rows. Labels vary by predicate,
    features do not: one Fold serves every predicate (the classifier study shares them)."""

    train: np.ndarray
    test: np.ndarray


class KernelCache:
    """One context's observations with their kernel matrix, for fitting many subsets.

    Unscaled SVC: one kernel (Gram or squared distances) for all rows. Standardized SVC:
    per fit, the training rows' StandardScaler scales the training and test rows, whose
    kernel is then built (the Pipeline's transform, the same values). LogisticRegression:
    the Pipeline's steps on the rows, its StandardScaler once per fold. :meth:`fold` +
    :meth:`predict` = :meth:`fit_predict`."""

    def __init__(self, spec: ClassifierSpec, X: np.ndarray):
        self.spec = spec
        self.X = X
        if spec.model != "svc" or spec.scale != "none":
            return
        if spec.kernel == "linear":
            self.gram = X @ X.T
        else:
            self.sqdist = _cdist(X, X, "sqeuclidean")

    def _gamma(self, Xt: np.ndarray) -> float:
        if self.spec.gamma == "scale":
            variance = Xt.var()
            return 1.0 / (Xt.shape[1] * variance) if variance > 0 else 1.0
        if self.spec.gamma == "auto":
            return 1.0 / self.X.shape[1]
        return float(self.spec.gamma)

    def fold(self, train: np.ndarray, test: np.ndarray) -> Fold:
        """The label-free part of fitting rows ``train`` and predicting rows ``test``."""
        spec = self.spec
        if spec.model != "svc":
            if spec.scale != "standard":
                return Fold(self.X[train], self.X[test])
            # The Pipeline's StandardScaler, fitted once for every predicate: the same
            # arrays its fit_transform and transform give the final estimator.
            from sklearn.preprocessing import StandardScaler

            scaler = StandardScaler().fit(self.X[train])
            return Fold(scaler.transform(self.X[train]), scaler.transform(self.X[test]))
        if spec.scale == "standard":
            z_train, z_test = _standard_scale(self.X[train], self.X[test])
            if spec.kernel == "linear":
                return Fold(z_train @ z_train.T, z_test @ z_train.T)
            gamma = self._gamma(z_train)
            return Fold(
                np.exp(-gamma * _cdist(z_train, z_train, "sqeuclidean")),
                np.exp(-gamma * _cdist(z_test, z_train, "sqeuclidean")),
            )
        # take(rows).take(columns): the same entries as np.ix_, without its overhead.
        if spec.kernel == "linear":
            columns = self.gram.take(train, axis=1)
            return Fold(columns.take(train, axis=0), columns.take(test, axis=0))
        gamma = self._gamma(self.X[train])
        columns = self.sqdist.take(train, axis=1)
        return Fold(np.exp(-gamma * columns.take(train, axis=0)), np.exp(-gamma * columns.take(test, axis=0)))

    def predict(self, fold: Fold, y_train: np.ndarray) -> np.ndarray:
        """Fit on a :meth:`fold`'s training part with labels ``y_train``, predict its test part."""
        constant = _constant(y_train, len(fold.test))
        if constant is not None:
            return constant
        if self.spec.model != "svc":
            # The Pipeline's final estimator on the fold's scaled rows, without the checks
            # of arrays this class made (their validation took a fifth of its fits' time).
            from sklearn import config_context

            with config_context(assume_finite=True, skip_parameter_validation=True):
                return self.spec.estimator().fit(fold.train, y_train).predict(fold.test).astype(np.int8)
        weights = _balanced(y_train) if self.spec.class_weight == "balanced" else None
        return _precomputed_fit_predict(fold.train, y_train, fold.test, self.spec.C, weights)

    def predict_each(self, train: np.ndarray, test: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
        """[predicate, test row]: for each row of ``labels`` [predicate, training object]
        (each object's ``n`` rows of ``train`` in order), the fit on rows ``train`` and its
        predictions of rows ``test``. The fold is built once (if any predicate needs a
        fit), and predicates whose training labels agree share one fit: libsvm and lbfgs
        are deterministic, so it is the fit each would have had."""
        first, which = distinct_rows(labels)
        distinct = np.asarray(labels)[first]
        fold, out = None, np.empty((len(distinct), len(test)), dtype=np.int8)
        for d, row in enumerate(distinct):
            y_train = np.repeat(row, n)
            constant = _constant(y_train, len(test))
            if constant is None and fold is None:
                fold = self.fold(train, test)
            out[d] = constant if constant is not None else self.predict(fold, y_train)
        return out[which]

    def fit_predict(self, train: np.ndarray, y_train: np.ndarray, test: np.ndarray) -> np.ndarray:
        """Fit on rows ``train`` and predict rows ``test`` (row indices into X)."""
        constant = _constant(y_train, len(test))
        if constant is not None:
            return constant
        return self.predict(self.fold(train, test), y_train)


def _precomputed_fit_predict(
    k_train: np.ndarray, y_train: np.ndarray, k_test: np.ndarray, C: float, class_weight: np.ndarray | None = None
) -> np.ndarray:
    """``SVC(kernel='precomputed', C=C).fit(k_train, y).predict(k_test)`` through the libsvm
    binding sklearn itself calls. SVC's input validation costs five times the fit on these
    70-observation problems; tests/test_classifiers_study.py checks the two agree.

    As in SVC, the classes are passed as indices 0 (-1) and 1 (+1) (``class_weight`` in
    that order, as SVC's ``class_weight_``); libsvm's decision value is positive for
    class 0, and a decision value of exactly 0 predicts class 1."""
    labels = (y_train > 0).astype(np.float64)
    support, _, _, dual_coef, intercept, *_ = _libsvm().fit(
        np.ascontiguousarray(k_train),
        labels,
        svm_type=0,
        kernel="precomputed",
        C=C,
        cache_size=200.0,
        class_weight=np.empty(0) if class_weight is None else np.asarray(class_weight, dtype=np.float64),
    )
    decision = k_test[:, support] @ dual_coef[0] + intercept[0]
    return np.where(decision <= 0, 1, -1).astype(np.int8)
