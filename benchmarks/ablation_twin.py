"""The shipped model's ImiPath_A*_Local and its prior-free twin against A*_Local on the ablations'
validation instances: WR (ties win), and wins / ties / losses with the sign test
(docs/ablations.md).

No training: the twin is untrained and the shipped model is ``default``. Usage (one thread)::

    OMP_NUM_THREADS=1 python benchmarks/ablation_twin.py
"""

from __future__ import annotations

from imipath.evaluation.ablation import TWIN, Protocol, paired, validation_queries, win_ratio
from imipath.evaluation.ablation.protocol import IMIPATH, REFERENCE
from imipath.evaluation.ablation.validation import rollouts
from imipath.planners.engine.registry import make_planner


def main() -> None:
    """Roll the three planners out on the instances of the full protocol and print the counts."""
    queries = validation_queries(Protocol())
    ref, twin, shipped = (rollouts(make_planner(p), queries) for p in (REFERENCE, TWIN, IMIPATH))
    for name, outs in ((TWIN, twin), (f"{IMIPATH} (shipped default)", shipped)):
        print(f"{name}: WR {win_ratio(outs, ref):.3f}; vs {REFERENCE}: {paired(outs, ref).text()}")
    print(f"{IMIPATH} (shipped default) vs {TWIN}: {paired(shipped, twin).text()}")


if __name__ == "__main__":
    main()
