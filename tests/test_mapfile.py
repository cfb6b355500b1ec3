"""The map file's optional extra arrays (cortical.mapfile.OPTIONAL_ARRAYS)."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.errors import MapError
from cortical.map import CorticalMap
from cortical.mapfile import OPTIONAL_ARRAYS, load, save


def _small():
    rng = np.random.default_rng(0)
    return CorticalMap(rng.uniform(-1, 1, (5, 2)), rng.uniform(-1, 1, (5, 3)), 0.1)


def test_extra_arrays_round_trip(tmp_path):
    cmap = _small()
    assert cmap.extra == {}
    name = sorted(OPTIONAL_ARRAYS)[0]
    edges = np.array([[0, 1], [1, 2]])
    path = cmap.save(tmp_path / "m.npz", extra={name: edges})
    back = CorticalMap.load(path)
    assert set(back.extra) == {name} and np.array_equal(back.extra[name], edges)
    again = load(save(back, tmp_path / "n.npz"))  # cmap.extra is written again
    assert np.array_equal(again.extra[name], edges)
    assert load(_small().save(tmp_path / "plain.npz")).extra == {}


def test_extra_arrays_are_checked(tmp_path):
    cmap = _small()
    name = sorted(OPTIONAL_ARRAYS)[0]
    with pytest.raises(MapError, match="not an optional map array"):
        cmap.save(tmp_path / "m.npz", extra={"unknown": np.zeros(3)})
    with pytest.raises(MapError, match="not an optional map array"):
        cmap.save(tmp_path / "m.npz", extra={"motor": np.zeros(3)})
    with pytest.raises(MapError, match="NaN or infinite"):
        cmap.save(tmp_path / "m.npz", extra={name: np.array([np.nan])})
    with pytest.raises(MapError, match="real numbers"):
        cmap.save(tmp_path / "m.npz", extra={name: np.array(["a"])})
    arrays = dict(np.load(cmap.save(tmp_path / "m.npz")))
    arrays[name] = np.array([1.0, np.inf])
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(MapError, match="NaN or infinite"):
        CorticalMap.load(tmp_path / "bad.npz")
