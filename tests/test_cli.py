"""The command line's core subcommands: output files, numbers, and one-line errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.cli import main


def test_appendix_prints_the_coefficients_beside_the_paper(capsys: pytest.CaptureFixture) -> None:
    assert main(["appendix", "--order", "7", "--dps", "40"]) == 0
    out = capsys.readouterr().out
    c = kt.homogeneous.potential_taylor(kt.RodParameters(), order=7)
    for k in range(2, 8):
        assert f"c{k}" in out
    assert f"{c[2]:.10f}"[:10] in out
    assert "5 of 5 printed coefficients agree" in out
    assert "inferred" in out


def test_strobe_writes_a_map_and_its_data(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    target = tmp_path / "sub" / "map.png"  # the folder does not exist yet
    rc = main(["strobe", "--omega-ratio", "0.6", "--orbits", "3", "--periods", "5",
               "--out", str(target)])
    assert rc == 0
    assert target.stat().st_size > 0
    data = np.load(target.with_suffix(".npz"))
    assert data["points"].shape == (3, 6, 2)
    direct = kt.strobe(kt.Rod.paper(omega_ratio=0.6), data["points"][:, 0], 5)
    # the CLI's progress bar integrates in chunks, which restarts the steps at round-off level
    # (amplified by the chaotic layer the orbit from theta = 0.3 lives in)
    np.testing.assert_allclose(direct.points, data["points"], rtol=0, atol=1e-11)


def test_orbit_writes_the_rod(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    target = tmp_path / "shape.png"
    assert main(["orbit", "--periods", "2", "--samples", "11", "--out", str(target)]) == 0
    data = np.load(target.with_suffix(".npz"))
    assert data["xyz"].shape == (11, 3)
    assert "max |theta - theta0|" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["strobe", "--alpha", "1.5", "--periods", "2"], "alpha must satisfy 0 <= alpha < 1"),
        (["strobe", "--force", "nan", "--periods", "2"], "force must be finite"),
        (["orbit", "--theta", "nan", "--periods", "1"], "initial must be finite"),
        (["appendix", "--dps", "5"], "--dps must be between"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv: list[str], match: str,
                                          capsys: pytest.CaptureFixture) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert match in err
    assert "Traceback" not in err


def test_argparse_rejects_malformed_options(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["strobe", "--orbits", "0"])
    assert exc.value.code == 2
    assert "must be a positive integer" in capsys.readouterr().err
