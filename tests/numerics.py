"""Numerical helpers shared by the tests (imported as a plain module from tests/)."""

from __future__ import annotations

import numpy as np


def central_difference(f, mu: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Gradient (N,) of a scalar function f at mu (N,) by central differences of step h."""
    g = np.zeros_like(mu)
    for j in range(mu.size):
        e = np.zeros_like(mu)
        e[j] = h
        g[j] = (f(mu + e) - f(mu - e)) / (2 * h)
    return g


def count_terms(monkeypatch, cls) -> dict:
    """Count the calls of ``cls.terms`` (a Python field's terms) in ``calls["n"]``."""
    calls = {"n": 0}
    terms = cls.terms

    def counted(self, mu, **kw):
        calls["n"] += 1
        return terms(self, mu, **kw)

    monkeypatch.setattr(cls, "terms", counted)
    return calls
