"""Small file helpers: atomic writes and YAML loading with located errors."""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ._yaml import MAX_YAML_BYTES, parse_yaml
from .errors import InputFileError

__all__ = [
    "atomic_write_text",
    "atomic_write_bytes",
    "atomic_write_chunks",
    "ensure_folder",
    "write_error",
    "load_yaml",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: a message shows at most this many characters of a path (its end)
_PATH_CHARS = 80

#: what to do about a failed write, by ``OSError.errno`` (None when the error carries none)
_WRITE_FIXES: dict[int | None, str] = {
    errno.ENOSPC: "free disk space or write to another disk",
    errno.EDQUOT: "free space within your quota or write elsewhere",
    errno.EISDIR: "give a file name, not a folder",
    errno.ENOTDIR: "a part of the folder path is a file: choose another output path",
    errno.EEXIST: "a part of the folder path is a file: choose another output path",
    errno.EACCES: "choose a folder you can write to",
    errno.EPERM: "choose a folder you can write to",
    errno.EROFS: "the disk is read-only: choose another output path",
    errno.ENAMETOOLONG: "choose a shorter file name",
}


def _short_path(path: str | Path) -> str:
    text = str(path)
    return text if len(text) <= _PATH_CHARS else "..." + text[-(_PATH_CHARS - 3) :]


def write_error(path: str | Path, exc: OSError, what: str = "cannot write") -> InputFileError:
    """The one-line :class:`InputFileError` for an OSError while writing ``path``.

    Parameters
    ----------
    path : str or Path
        The destination (named in the message, at most its last 80 characters).
    exc : OSError
        The error; its ``strerror`` (e.g. "No space left on device") is quoted.
    what : str
        What failed ("cannot write", "cannot create the folder").
    """
    reason = exc.strerror or type(exc).__name__
    fix = _WRITE_FIXES.get(exc.errno, "choose another output path")
    return InputFileError(f"{what} ({reason})", _short_path(path), fix)


def ensure_folder(folder: str | Path, for_path: str | Path | None = None) -> Path:
    """Create ``folder`` (and its parents) if missing; an OSError is an :class:`InputFileError`.

    Parameters
    ----------
    folder : str or Path
        Folder to create.
    for_path : str or Path, optional
        The file that will be written there (named in the message instead).
    """
    folder = Path(folder)
    where = folder if for_path is None else for_path
    if folder.exists() and not folder.is_dir():
        raise InputFileError(
            f"{_short_path(folder)} is a file, not a folder",
            _short_path(where),
            "rename that file or choose another output path",
        )
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:  # a parent is a file
        raise InputFileError(
            "a part of the folder path is a file", _short_path(where), _WRITE_FIXES[errno.ENOTDIR]
        ) from None
    except OSError as exc:
        raise write_error(where, exc, "cannot create the folder") from None
    return folder


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder + rename).

    A failure (no space, a folder in the way, a file where a folder should be,
    no permission) leaves an existing file at ``path`` as it was and no
    temporary file behind.

    Parameters
    ----------
    path : str or Path
        Destination; its folder is created if missing.
    data : bytes
        Content.

    Returns
    -------
    Path
        The destination path.

    Raises
    ------
    InputFileError
        Naming the path, the system's reason and a fix.
    """
    return atomic_write_chunks(path, (data,))


def atomic_write_chunks(path: str | Path, chunks: Iterable[bytes]) -> Path:
    """Write the concatenation of ``chunks`` to ``path`` atomically, one chunk at a time.

    As :func:`atomic_write_bytes` (temporary file in the same folder, synced,
    then renamed over ``path``), without the whole content in memory.

    Parameters
    ----------
    path : str or Path
        Destination; its folder is created if missing.
    chunks : iterable of bytes
        The content, in order.

    Returns
    -------
    Path
        The destination path.

    Raises
    ------
    InputFileError
        Naming the path, the system's reason and a fix.
    """
    path = Path(path)
    ensure_folder(path.parent, path)
    if path.is_dir():
        raise InputFileError(
            "is a folder, not a file", _short_path(path), _WRITE_FIXES[errno.EISDIR]
        )
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name[:40]}.", suffix=".tmp")
    except OSError as exc:
        raise write_error(path, exc) from None
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            for chunk in chunks:
                fh.write(chunk)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise write_error(path, exc) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically.

    Parameters
    ----------
    path : str or Path
        Destination; its folder is created if missing.
    text : str
        Content.

    Returns
    -------
    Path
        The destination path.
    """
    return atomic_write_bytes(path, text.encode("utf-8"))


def load_yaml(path: str | Path, what: str = "YAML file") -> object:
    """Read a YAML file safely (:mod:`sbwopt._yaml`); every problem is an :class:`InputFileError`.

    Aliases beyond a small budget, nesting beyond 64 levels and duplicate keys
    are refused; scalars follow YAML 1.2 (``yes``, ``3:20`` and ``0755`` are strings).

    Parameters
    ----------
    path : str or Path
        File to read.
    what : str
        What the file is, for messages ("catalogue", "vehicle file").
    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"{what} not found", str(path), "check the path")
    try:
        if path.stat().st_size > MAX_YAML_BYTES:
            raise InputFileError(
                f"the {what} is larger than {MAX_YAML_BYTES} bytes",
                str(path),
                "split it into several files",
            )
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"cannot read {what} ({exc})", str(path)) from None
    return parse_yaml(text, str(path), what)
