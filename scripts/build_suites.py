"""Regenerate the stored benchmark suites (``src/imipath/evaluation/suite_data``).

Usage::

    python scripts/build_suites.py            # every stored suite
    python scripts/build_suites.py small fov  # just these
    python scripts/build_suites.py --check    # compare with a fresh build, write nothing

Bump a suite's ``version`` in :mod:`imipath.evaluation.suites` whenever its instances change
(new generator code changes them too; the golden test in ``tests/test_suites.py`` notices).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from imipath.evaluation.builders import build_generated_suite
from imipath.evaluation.suites import SUITES, read_stored_suite, suite_spec, write_stored_suite

FOLDER = Path(__file__).resolve().parents[1] / "src" / "imipath" / "evaluation" / "suite_data"


def main(argv: list[str] | None = None) -> int:
    stored = [n for n, s in ((n, suite_spec(n)) for n in SUITES) if s.kind == "generated"]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", choices=[[], *stored], help="suites (default: all)")
    parser.add_argument("--check", action="store_true", help="only compare with a fresh build")
    args = parser.parse_args(argv)
    bad = 0
    for name in args.names or stored:
        t0 = time.perf_counter()
        suite = build_generated_suite(suite_spec(name))
        took = time.perf_counter() - t0
        if args.check:
            try:
                same = read_stored_suite(name, FOLDER).checksum == suite.checksum
            except Exception as exc:  # noqa: BLE001 - report any unreadable file as a mismatch
                print(f"{name}: cannot read the stored suite: {exc}")
                same = False
            bad += not same
            print(f"{name}: {'matches' if same else 'DIFFERS'} ({took:.1f} s)")
        else:
            npz, _ = write_stored_suite(suite, FOLDER)
            print(
                f"{name}: {len(suite)} instances, {suite.checksum[:12]}, "
                f"{npz.stat().st_size / 1024:.0f} KiB ({took:.1f} s)"
            )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
