"""The version, in one place (pyproject.toml reads it from here), cheap to import."""

__version__ = "0.1.0"
