"""Named things of one kind -- impact models, targets -- registered in one place each.

In the manner of pooltool's ``physics/resolve``: each kind has a typed contract (a
``Protocol``) and one :class:`Registry` that maps names to implementations. Commands read
the registry when they run (their ``--model`` and ``--target`` choices, the table columns,
the plots' model lists), so a new entry registered anywhere -- a module of its own, a test
file -- appears everywhere without a change to the callers.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Generic, TypeVar

from .errors import CatchplanError

T = TypeVar("T")


class UnknownName(CatchplanError):
    """A name that is not registered (an unknown model or target)."""


#: The name earlier versions used for :class:`UnknownName`.
UnknownModel = UnknownName


class Registry(Generic[T]):
    """Named objects of one kind, in registration order.

    Parameters
    ----------
    kind : str
        What the entries are, for messages ("ball impact model").
    """

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._items: dict[str, T] = {}

    def register(self, item: T, name: str | None = None) -> T:
        """Add an entry.

        Parameters
        ----------
        item : T
            The entry.
        name : str, optional
            Its name (default ``item.name``).

        Returns
        -------
        T
            ``item``, so that ``X = REGISTRY.register(X(...))`` reads as one line.

        Raises
        ------
        ValueError
            Where the name is already registered.
        """
        key = name or getattr(item, "name")  # noqa: B009 (T is any named thing)
        if key in self._items:
            raise ValueError(f"{self.kind} {key!r} is already registered")
        self._items[key] = item
        return item

    def unregister(self, name: str) -> T:
        """Remove an entry.

        Parameters
        ----------
        name : str
            The entry's name.

        Returns
        -------
        T
            The entry removed.

        Raises
        ------
        KeyError
            Where there is none by that name.
        """
        return self._items.pop(name)

    @contextmanager
    def registered(self, item: T, name: str | None = None) -> Iterator[T]:
        """An entry registered for the duration of a ``with`` block (tests, plug-ins).

        Parameters
        ----------
        item : T
            The entry.
        name : str, optional
            Its name (default ``item.name``).

        Yields
        ------
        T
            ``item``; it is unregistered when the block ends, however it ends.
        """
        key = name or getattr(item, "name")  # noqa: B009 (T is any named thing)
        self.register(item, key)
        try:
            yield item
        finally:
            self.unregister(key)

    def get(self, name: str) -> T:
        """The entry of a name.

        Parameters
        ----------
        name : str
            A registered name.

        Returns
        -------
        T
            The entry.

        Raises
        ------
        UnknownName
            Where there is none, listing the registered names (one line, for the command line).
        """
        try:
            return self._items[name]
        except KeyError:
            raise UnknownName(
                f"unknown {self.kind} {name!r}; available: {', '.join(self._items)}") from None

    def names(self) -> list[str]:
        """The registered names.

        Returns
        -------
        list of str
            In registration order.
        """
        return list(self._items)

    def items(self) -> list[tuple[str, T]]:
        """The registered entries with their names.

        Returns
        -------
        list of (str, T)
            (name, entry) pairs in registration order.
        """
        return list(self._items.items())

    def __iter__(self) -> Iterator[T]:
        return iter(self._items.values())

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __len__(self) -> int:
        return len(self._items)
