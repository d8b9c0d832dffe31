"""Atomic file output: write under a temporary name in the target folder, then rename into place.

A reader (or a resumed run) therefore sees either the complete old file or the complete new one, never a
partial file, and a failed or killed write leaves nothing behind but, at worst, a `*.tmp` file.
Torch- and mujoco-free; every writer of the toolkit uses these.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _default_mode() -> int:
    return 0o666 & ~_umask()


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success it replaces `path`, on an exception it is removed.

    For libraries that write to a path themselves (h5py, numpy.savez, cv2.imwrite: give a matching `suffix`).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _default_mode())  # mkstemp makes 0600 files; give the file the usual permissions
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "wb", encoding: str | None = None) -> Iterator[IO]:
    """Open a temporary file for writing that replaces `path` (flushed and fsynced) when the block ends."""
    if "w" not in mode:
        raise ValueError(f"atomic_open is for writing, got mode {mode!r}")
    if "b" not in mode and encoding is None:
        encoding = "utf-8"
    with atomic_path(path) as tmp, open(tmp, mode, encoding=encoding) as f:
        yield f
        f.flush()
        os.fsync(f.fileno())


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write bytes or text (UTF-8) to `path` atomically; returns the path."""
    with atomic_open(path, "wb") as f:
        f.write(data.encode("utf-8") if isinstance(data, str) else data)
    return Path(path)


def json_default(o: Any) -> Any:
    """JSON for numpy scalars and arrays and paths (for json.dumps(default=...))."""
    import numpy as np

    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def finite_json(value: Any) -> Any:
    """`value` with numpy values made plain, keys made strings and NaN / infinities made None (JSON null)."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        return finite_json(value.tolist())
    return value


def atomic_write_json(path: str | os.PathLike, obj: Any, *, nan_as_null: bool = False, **dumps_kwargs: Any) -> Path:
    """Write `obj` as indented JSON (numpy values converted) atomically; returns the path.

    With `nan_as_null`, NaN and infinities are written as null (:func:`finite_json`), so the file is strict JSON.
    """
    dumps_kwargs.setdefault("indent", 2)
    dumps_kwargs.setdefault("default", json_default)
    if nan_as_null:
        obj, dumps_kwargs["allow_nan"] = finite_json(obj), False
    return atomic_write(path, json.dumps(obj, **dumps_kwargs) + "\n")


def _existing_ancestor(path: Path) -> Path:
    for p in path.parents:
        if p.exists():
            return p
    return Path(".")


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> Path:
    """Check, before any work, that `path` can be (or is) a folder to write into; InputError naming it if not."""
    from pedrec.errors import InputError

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{p}: is an existing file, expected a folder for the {what}", path=p)
    if not p.exists():
        parent = _existing_ancestor(p)
        if not parent.is_dir():
            raise InputError(f"{parent}: is a file, so the {what} {p} cannot be created there", path=parent)
        if not os.access(parent, os.W_OK | os.X_OK):
            raise InputError(f"{parent}: not writable, so the {what} {p} cannot be created there", path=parent)
    elif not os.access(p, os.W_OK | os.X_OK):
        raise InputError(f"{p}: the {what} is not writable", path=p)
    return p


def check_output_file(path: str | os.PathLike, what: str = "output file") -> Path:
    """Check, before any work, that a file can be written at `path` (not a folder, its folder creatable)."""
    from pedrec.errors import InputError

    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a folder, expected a file name for the {what}", path=p)
    if str(path).endswith(("/", os.sep)):
        raise InputError(f"{p}: names a folder, expected a file name for the {what}", path=p)
    parent = p.parent if p.parent.exists() else _existing_ancestor(p)
    if not parent.is_dir():
        raise InputError(f"{parent}: is a file, so the {what} {p} cannot be written there", path=parent)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{parent}: not writable, so the {what} {p} cannot be written there", path=parent)
    return p


@contextmanager
def atomic_dir(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary folder for outputs that become `path` when the block ends without an error.

    The temporary folder sits in the nearest existing folder above `path` (same file system, so the final
    step is a rename). If `path` already exists, the new files are moved into it, replacing files of the
    same name. On an error the temporary folder is removed and `path` is left as it was: nothing half-written.
    """
    import shutil

    path = Path(path)
    check_output_dir(path)
    anchor = _existing_ancestor(path) if not path.exists() else path.parent
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".partial", dir=anchor))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp, path)
        else:
            for entry in sorted(tmp.iterdir()):
                target = path / entry.name
                if target.is_dir() and not target.is_symlink():
                    shutil.rmtree(target)
                os.replace(entry, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
