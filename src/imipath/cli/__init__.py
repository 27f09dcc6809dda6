"""The ``imipath`` command-line tool."""
