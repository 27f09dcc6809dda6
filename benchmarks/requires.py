"""What a benchmark script needs beyond ``pip install imipath``: a missing extra ends the script
with one line naming the extra to install (exit code 2), before any work."""

from __future__ import annotations

import sys
from pathlib import Path

from imipath.errors import MissingExtraError
from imipath.extras import require_extra


def require(*extras: str) -> None:
    """Exit with one line on stderr unless every package of each extra is installed."""
    for extra in extras:
        try:
            require_extra(extra)
        except MissingExtraError as exc:
            print(f"{Path(sys.argv[0]).name}: {exc}", file=sys.stderr)
            raise SystemExit(2) from None
