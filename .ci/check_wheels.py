"""Fail when installing the project as README says would build a dependency from source.

Runs ``pip install --dry-run --report`` for each requirement given on the command line (by
default README's ``.`` and ``.[test]``, and the ``.[dev]`` that CI adds) and exits non-zero
when pip would take anything but a wheel for a dependency. An sdist means a build on the user's
machine: heyoka's needs an LLVM toolchain that a fresh machine does not have (heyoka 7.15.0 was
released with wheels for CPython >= 3.12 only, and pip preferred its sdist on 3.11).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path


def sdists(requirement: str) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.json"
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "--dry-run", "--quiet", "--ignore-installed",
             "--report", str(report), requirement],
            check=True,
        )
        items = json.loads(report.read_text())["install"]
    bad = []
    for item in items:
        url = item["download_info"]["url"]
        name = item["metadata"]["name"]
        if name != "kirchtaylor" and not url.endswith(".whl"):
            bad.append(f"{name} {item['metadata']['version']} from {url}")
    return bad


def main(requirements: list[str]) -> int:
    failed = False
    for requirement in requirements or [".", ".[test]", ".[dev]"]:
        bad = sdists(requirement)
        for line in bad:
            print(f"check_wheels: pip install '{requirement}' would build from source: {line}",
                  file=sys.stderr)
        failed = failed or bool(bad)
        if not bad:
            print(f"check_wheels: pip install '{requirement}': wheels only")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
