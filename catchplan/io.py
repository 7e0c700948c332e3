"""Writing finished files atomically: a temporary file beside the target, then a rename.

A reader never sees half a file, and an error or Ctrl-C part-way leaves whatever was at
the path before untouched. The file gets the mode a plain ``open`` would give it: an
existing file keeps its mode, a new one gets 0666 less the umask (``tempfile.mkstemp``
alone would leave every file 0600).
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import CatchplanError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def new_file_mode(path: str | os.PathLike) -> int:
    """The permission bits ``path`` should have: its own if it exists, else 0666 & ~umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        return 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    Only a regular file (or a new path) is written: a device, FIFO or folder at ``path`` is
    refused (renaming over ``/dev/null`` would replace the device itself).
    """
    target = Path(path)
    if target.exists() and not target.is_file():
        raise CatchplanError(f"{str(target)!r} is not a regular file (a device, FIFO or "
                             f"folder); give the path of a file to write")
    try:
        mode = new_file_mode(target)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part",
                                   dir=target.parent if str(target.parent) else ".")
    except OSError as exc:
        raise CatchplanError(f"cannot write {str(target)!r}: {exc.strerror or exc}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def checkout_root() -> Path | None:
    """The source checkout catchplan runs from (an editable install: the folder holding
    ``pyproject.toml`` and ``figures/`` beside the package), or None for an installed
    wheel."""
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and (root / "figures").is_dir():
        return root
    return None


def find_input(path: str | os.PathLike) -> Path:
    """An input file by the path given, or -- where that is relative and names nothing
    here -- the checkout's file of that path (:func:`checkout_root`), so that the
    committed records (``figures/...``) read from any directory. ``path`` itself where
    neither exists (the caller says so)."""
    p = Path(path)
    if p.exists() or p.is_absolute():
        return p
    root = checkout_root()
    if root is not None and (root / p).exists():
        return root / p
    return p
