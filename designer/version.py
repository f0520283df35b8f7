"""The package version (bottom layer: importable from anywhere in ``designer``)."""

__all__ = ["__version__"]

__version__ = "0.1.0"
"""The version of the gabor-designer package (``pyproject.toml`` has the same)."""
