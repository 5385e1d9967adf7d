"""The engine against the numbers of a named earlier commit (tests/data/regression.npz,
made by tests/data/make_regression.py): bit for bit on the machine kind and heyoka version
that made them, to 1e-12 elsewhere."""

from __future__ import annotations

import importlib.util
import json
import platform
from pathlib import Path

import heyoka as hy
import numpy as np
import pytest

DATA = Path(__file__).parent / "data"


def _script() -> object:
    spec = importlib.util.spec_from_file_location("make_regression", DATA / "make_regression.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def now() -> dict[str, np.ndarray]:
    return _script().cases()  # type: ignore[attr-defined,no-any-return]


def test_matches_reference(now: dict[str, np.ndarray]) -> None:
    ref = np.load(DATA / "regression.npz")
    meta = json.loads(str(ref["meta"]))
    same_kind = (meta["heyoka"] == hy.__version__ and meta["simd"] == hy.recommended_simd_size()
                 and meta["machine"] == platform.machine())
    names = sorted(set(ref.files) - {"meta"})
    assert names == sorted(now), "the cases changed: regenerate the reference at a commit"
    for name in names:
        if same_kind:
            np.testing.assert_array_equal(now[name], ref[name], err_msg=name)
        else:
            np.testing.assert_allclose(now[name], ref[name], rtol=0, atol=1e-12, err_msg=name)
