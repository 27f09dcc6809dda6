"""imipath inside other environments (each behind its own extra): :mod:`.pogema`."""
