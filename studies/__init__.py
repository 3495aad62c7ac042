"""Studies: documents that measure the code and write the numbers the docs quote.

Run each from the repository root as a module, e.g. ``python -m studies.solver``. None is
part of the test suite; tests check the docs' numbers against the studies' JSON files.
"""
