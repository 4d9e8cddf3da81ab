"""The command line: ``passivewalk <command>`` (:func:`main`); one module per command family."""

from passivewalk.cli.main import main

__all__ = ["main"]
