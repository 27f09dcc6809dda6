"""Pictures: maps, executed paths, view windows (matplotlib, imported only here)."""
