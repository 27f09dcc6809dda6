#!/usr/bin/env bash
# Mutation testing of the path checker, the paired statistics, the leakage counts, the model
# provenance, the observation window and the A* search core (docs/robustness.md). Not part of
# CI: it takes tens of minutes on one core.
#
#   bash scripts/mutation.sh            # both runs
#   bash scripts/mutation.sh pure       # the five pure-Python modules only
#   bash scripts/mutation.sh astar      # src/imipath/search/astar.py only
#
# Needs mutmut (the dev extra). One worker (--max-children 1), niced. Each mutant runs only the
# tests of the selection that reach its function (mutmut's stats run).
#
# pure: mutmut's configuration is [tool.mutmut] in pyproject.toml (the modules and the test
#   files); results under mutants/.
# astar: the search core is numba-compiled and mutmut skips decorated functions, so the run
#   happens in a staged copy, build/mutation-astar/, whose astar.py has its @njit lines removed
#   (what NUMBA_DISABLE_JIT=1 does at run time: the same Python functions, uncompiled), with
#   NUMBA_DISABLE_JIT=1 for every other compiled module. Results under
#   build/mutation-astar/mutants/.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-all}"
limit="${MUTATION_TIMEOUT:-3600}"

if [[ "$what" == all || "$what" == pure ]]; then
    rm -rf mutants
    nice -n 10 timeout "$limit" mutmut run --max-children 1 > /dev/null || true
    python scripts/mutation_report.py mutants --survivors
fi

if [[ "$what" == all || "$what" == astar ]]; then
    stage=build/mutation-astar
    rm -rf "$stage"
    mkdir -p "$stage"
    cp -r src tests "$stage"/
    find "$stage" -name __pycache__ -prune -exec rm -rf {} +
    sed -i '/^@njit/d' "$stage/src/imipath/search/astar.py"
    cat > "$stage/pyproject.toml" <<'EOF'
[tool.mutmut]
source_paths = ["src"]
only_mutate = ["src/imipath/search/astar.py"]
pytest_add_cli_args_test_selection = [
    "tests/test_astar_core.py",
    "tests/test_astar.py::test_hand_made_corridor",
    "tests/test_astar.py::test_straight_line_expands_only_the_path",
    "tests/test_astar.py::test_start_equals_goal_and_unreachable_goal",
    "tests/test_astar.py::test_inputs_are_normalised",
    "tests/test_astar.py::test_bad_input_raises_typed_errors",
    "tests/test_dijkstra.py::test_known_field",
    "tests/test_dijkstra.py::test_errors",
]
pytest_add_cli_args = ["-p", "no:cacheprovider", "-q"]
EOF
    (cd "$stage" && NUMBA_DISABLE_JIT=1 nice -n 10 timeout "$limit" mutmut run --max-children 1 > /dev/null || true)
    python scripts/mutation_report.py "$stage/mutants" --survivors
fi
