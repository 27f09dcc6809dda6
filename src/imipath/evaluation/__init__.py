"""Evaluation: benchmark suites, metrics, significance marks and the benchmark runner.

Typical use::

    from imipath.evaluation import load_suite, run_bench

    summary = run_bench(load_suite("large"), ["astar_global", "astar_local"], "runs/large")
    print(summary.to_markdown())
"""

from imipath.evaluation.builders import load_suite
from imipath.evaluation.metrics import (
    INSTANCE_COLUMNS,
    InstanceRecord,
    PlannerMetrics,
    count_turns,
    summarize,
)
from imipath.evaluation.report import SUMMARY_COLUMNS, Summary, summarize_records, write_summary
from imipath.evaluation.runner import read_instances, run_bench, shared_options
from imipath.evaluation.stats import Mark, significance_mark
from imipath.evaluation.suites import (
    EVAL_SEED_TAG,
    SUITES,
    Suite,
    SuiteInstance,
    SuiteSpec,
    list_suites,
    suite_spec,
)

__all__ = [
    "EVAL_SEED_TAG",
    "INSTANCE_COLUMNS",
    "SUITES",
    "SUMMARY_COLUMNS",
    "InstanceRecord",
    "Mark",
    "PlannerMetrics",
    "Suite",
    "SuiteInstance",
    "SuiteSpec",
    "Summary",
    "count_turns",
    "list_suites",
    "load_suite",
    "read_instances",
    "run_bench",
    "shared_options",
    "significance_mark",
    "summarize",
    "summarize_records",
    "suite_spec",
    "write_summary",
]
