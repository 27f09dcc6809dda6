"""Exit codes of the ``imipath`` command (shared by :mod:`imipath.cli.main` and the subcommands)."""

EXIT_OK = 0
"""Success (for ``plan`` and ``scen``: the query was solved)."""

EXIT_BAD_INPUT = 2
"""Bad input: one line on stderr says what is wrong."""

EXIT_NOT_SOLVED = 3
"""A query that was not solved (``no_path``, ``max_steps``, ``collision``)."""

EXIT_INTERRUPTED = 130
"""Interrupted (Ctrl-C)."""
