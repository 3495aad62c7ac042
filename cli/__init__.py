"""The stringsplice command line (installed as ``stringsplice.cli``)."""
