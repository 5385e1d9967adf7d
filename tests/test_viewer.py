"""The report's 3D rod viewer: self-contained data for each rod, valid JavaScript."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.present.viewer import _SCRIPT, viewer_html


def test_viewer_carries_each_rod_thinned_and_nothing_external() -> None:
    rod = kt.Rod(kt.RodParameters())
    o = kt.orbit(rod, (rod.theta0, 0.0), 100.0, 2001)
    page = viewer_html({"a": ("helix", o), "b": ("missing", None)}, max_points=300)
    data = json.loads(re.search(r"id='kt-rods'>(.*?)</script>", page, re.S).group(1))
    assert list(data) == ["a"]
    xyz = np.array(data["a"]["xyz"])
    assert xyz.shape == (300, 3)
    np.testing.assert_allclose(xyz[-1], o.xyz[-1], atol=5e-4)
    np.testing.assert_allclose(np.linalg.norm(data["a"]["d1"], axis=1), 1.0, atol=3e-3)
    assert "http" not in page and "src=" not in page
    assert viewer_html({}) == ""


@pytest.mark.skipif(shutil.which("node") is None, reason="node is not installed")
def test_viewer_script_parses(tmp_path: Path) -> None:
    js = tmp_path / "viewer.js"
    js.write_text(_SCRIPT)
    run = subprocess.run(["node", "--check", str(js)], capture_output=True, text=True,
                         check=False)
    assert run.returncode == 0, run.stderr
