"""The paper's method: classifiers, reliability weights, Eq. 1, surrogate estimators, exploration policies."""
