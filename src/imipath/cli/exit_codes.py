"""Exit codes of the ``imipath`` command and the wording of OS errors (shared by
:mod:`imipath.cli.main` and the subcommands)."""

EXIT_OK = 0
"""Success (for ``plan`` and ``scen``: the query was solved)."""

EXIT_STALE = 1
"""``docs --check``: a page's figure differs from its results file (one line each on stderr)."""

EXIT_BAD_INPUT = 2
"""Bad input: one line on stderr says what is wrong."""

EXIT_NOT_SOLVED = 3
"""A query that was not solved (``no_path``, ``stalled``, ``max_steps``, ``collision``)."""

EXIT_INTERRUPTED = 130
"""Interrupted (Ctrl-C)."""

EXIT_TERMINATED = 143
"""Stopped by SIGTERM (what ``timeout`` and ``kill`` send): 128 + 15, as the shell reports it."""

EXIT_BROKEN_PIPE = 141
"""Stdout closed early (``imipath ... | head``): nothing more is printed, as SIGPIPE would."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Python runs next: every cleanup that Ctrl-C runs (rows flushed,
    workers stopped, temporary folders removed) runs for it too."""


def describe_os_error(exc: OSError, path: object = None) -> str:
    """``PATH: reason`` for a failed read or write (``str(exc)`` without the errno prefix).

    ``path`` names the file when the error does not (a full disk, say).
    """
    if exc.strerror is None:
        return f"{path}: {exc}" if path is not None else str(exc)
    names = [str(f) for f in (exc.filename, exc.filename2) if f is not None]
    names = names or ([str(path)] if path is not None else [])
    return ": ".join([" -> ".join(names), exc.strerror] if names else [exc.strerror])
