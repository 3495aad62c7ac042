"""Studies: scripts that measure the package and write the numbers docs/ quotes.

Run from the repository root as modules, e.g. ``python -m studies.simulation``.
"""
