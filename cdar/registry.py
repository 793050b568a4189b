"""Named classes, found by name: the planners and the executors.

A class joins a registry with the registry's :meth:`Registry.register`
decorator, under its ``name`` attribute; the package that holds the built-in
ones is imported on the first look-up, so importing it registers them.

>>> from cdar.errors import CdarError
>>> shapes = Registry("shape", package="cdar.errors", error=CdarError)
>>> @shapes.register
... class Square:
...     name = "square"
>>> shapes.get("square") is Square, shapes.names()
(True, ['square'])
>>> shapes.get("circle")
Traceback (most recent call last):
...
cdar.errors.CdarError: unknown shape 'circle'; known shapes: square
"""

from __future__ import annotations

import importlib
from typing import Generic, TypeVar

from cdar.errors import CdarError

T = TypeVar("T", bound=type)


class Registry(Generic[T]):
    """Classes of one kind by ``name``; ``package`` holds the built-in ones, ``error`` is raised for an unknown name."""

    def __init__(self, kind: str, package: str, error: type[CdarError] = CdarError):
        self.kind, self.package, self.error = kind, package, error
        self._classes: dict[str, T] = {}

    def register(self, cls: T) -> T:
        """Class decorator: make ``cls`` findable by its ``name``."""
        self._classes[cls.name] = cls
        return cls

    def get(self, name: str) -> T:
        """The class registered under ``name``; an unknown name lists the known ones."""
        importlib.import_module(self.package)  # importing the package registers the built-in classes
        try:
            return self._classes[name]
        except KeyError:
            known = ", ".join(sorted(self._classes))
            raise self.error(f"unknown {self.kind} {name!r}; known {self.kind}s: {known}") from None

    def names(self) -> list[str]:
        """Names of every registered class."""
        importlib.import_module(self.package)
        return sorted(self._classes)
