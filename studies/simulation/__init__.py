"""The simulation study: RATTLE against DOP853, uniform and graded chains, the whip.

    python -m studies.simulation            # from the repository root, ~10 min on 2 cores

writes docs/simulation-numbers.json and docs/img/simulation-*.png. docs/simulation.md is
written by hand and quotes the JSON; tests/test_simulation_numbers.py checks every quoted
number against it.
"""
