"""The solver study: speed against accuracy for the splice solver, the fields and the CLI.

    python -m studies.solver            # about 2 minutes: writes studies/solver/results.json
                                        # and docs/img/work-precision.png
    python -m studies.solver --quick    # smaller sweeps; prints the JSON only

docs/performance.md (its solver sections, written by hand) quotes these numbers, and
tests/test_performance_doc.py checks each quoted number against results.json.

Modules: ``reference`` (the independent 40-digit mpmath module and its table),
``baseline`` (the naive brentq loop on the paper's printed equations), ``solver`` (kinks
per second, accuracy, high precision, the E minimum), ``fields`` (fields at the extremes,
their cost, checks against resolution), ``command`` (the command line end to end),
``figure`` (the work-precision figure). Each returns frozen dataclasses.
"""
