"""opspace: Khatib's operational-space control framework as Drake (pydrake) systems."""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("opspace")
except _metadata.PackageNotFoundError:  # a source tree without an install
    __version__ = "0+unknown"
