"""The map's lateral connections: the competitive Hebbian rule, its ageing, the stored graph."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.lateral import Lateral, competitive_hebbian


def _grid(n: int) -> np.ndarray:
    g = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1).reshape(-1, 2)
    return g.astype(float)


def test_hebbian_rule_connects_voronoi_neighbours_of_a_grid():
    """On a square grid of prototypes with postures spread uniformly over it, the first and
    second winners are always grid neighbours (4-neighbourhood or a diagonal), and every
    4-neighbour pair is found."""
    P = _grid(6)
    rng = np.random.default_rng(0)
    X = rng.uniform(-0.5, 5.5, size=(40000, 2))
    lat = competitive_hebbian(P, X)
    d = np.abs(P[lat.edges[:, 0]] - P[lat.edges[:, 1]])
    assert np.all(d.max(1) <= 1.0)  # never further than one cell
    four = {(i, j) for i in range(len(P)) for j in range(i + 1, len(P))
            if np.abs(P[i] - P[j]).sum() == 1}
    got = {tuple(e) for e in lat.edges.tolist()}
    assert four <= got
    assert lat.stats()["components"] == 1


def test_ageing_removes_connections_no_posture_refreshes():
    """A connection of an element that keeps winning without refreshing it ages out: element 1
    is first connected to 0, then wins 500 times with 2 as its second winner."""
    P = np.array([[0.0], [1.0], [2.0]])
    X = np.r_[np.full(100, 0.45), np.full(500, 1.2)][:, None]
    old = competitive_hebbian(P, X[:100], max_age=50, batch=10)
    assert {tuple(e) for e in old.edges.tolist()} == {(0, 1)}
    lat = competitive_hebbian(P, X, max_age=50, batch=10)
    # element 1 wins 500 times with second winner 2: its connection to 0 ages out
    assert {tuple(e) for e in lat.edges.tolist()} == {(1, 2)}
    keep = competitive_hebbian(P, X, max_age=10_000, batch=10)
    assert {tuple(e) for e in keep.edges.tolist()} == {(0, 1), (1, 2)}


def test_adjacency_is_symmetric_with_prototype_distances():
    P = _grid(4)
    lat = competitive_hebbian(P, np.random.default_rng(1).uniform(-0.5, 3.5, (5000, 2)))
    A = lat.adjacency(P)
    assert (abs(A - A.T)).max() == 0
    i, j = lat.edges[0]
    assert A[i, j] == pytest.approx(np.linalg.norm(P[i] - P[j]))
    assert A.nnz == 2 * len(lat)


@pytest.mark.parametrize("edges, age, message", [
    (np.array([[1, 0]]), np.zeros(1), "pairs i < j"),
    (np.array([[0, 9]]), np.zeros(1), "pairs i < j"),
    (np.zeros((1, 3), int), np.zeros(1), "must be"),
    (np.array([[0, 1]]), np.zeros(2), "lateral_age"),
])
def test_malformed_connections_are_refused(edges, age, message):
    with pytest.raises(ValueError, match=message):
        Lateral(edges, age, 5)
