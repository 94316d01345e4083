"""The ``mtshapelets`` command line (optional to the core library)."""

from mtshapelets.cli.main import main

__all__ = ["main"]
