"""Rebuild the stored ``dynamic`` suite and the shipped scenario copies.

Usage::

    python scripts/build_dynamic_suite.py           # write src/imipath/evaluation/suite_data/
    python scripts/build_dynamic_suite.py --check   # fail if the stored files differ, write nothing

The suite is drawn by :func:`imipath.evaluation.dynamic.build_dynamic_suite`; the scenarios are
``examples/scenes/*.json``, copied into the package data (``suite_data/scenes/``) so that
``imipath reproduce --tables dynamic`` finds them in an installed package.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from imipath.evaluation.dynamic import SCENARIOS, build_dynamic_suite, write_dynamic_suite

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "src" / "imipath" / "evaluation" / "suite_data"
EXAMPLES = ROOT / "examples" / "scenes"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the stored files only")
    args = parser.parse_args(argv)
    scenes = build_dynamic_suite()
    if args.check:
        with tempfile.TemporaryDirectory() as tmp:
            fresh = write_dynamic_suite(tmp, scenes).read_text()
        same = fresh == (DATA / "dynamic.json").read_text()
        print("dynamic.json is current" if same else "dynamic.json differs from a fresh build")
        return 0 if same else 1
    print(f"wrote {write_dynamic_suite(DATA, scenes)}")
    (DATA / "scenes").mkdir(exist_ok=True)
    for _, stem in SCENARIOS:
        shutil.copy(EXAMPLES / f"{stem}.json", DATA / "scenes" / f"{stem}.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
