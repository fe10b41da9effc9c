"""The package version (kept equal to the one in pyproject.toml and Cargo.toml by a test)."""

__version__ = "0.1.0"
