"""Built bodies on disk, by their parameters: ``$SIMGEN_CACHE_DIR`` (default ``~/.cache/simgen``)/bodies/.

An entry is one ``.npz`` of plain arrays (no pickles) named by a hash of its key (the body's parameters plus
whatever the build depends on, e.g. the Anny basis version); the key itself and a SHA-256 of the arrays are
stored inside, so an entry is only used when it is complete and is the body asked for. Entries are written under
a temporary name and renamed into place. An unreadable, truncated or mismatching entry is reported with one line
naming the file, removed and rebuilt. The folder keeps at most ``MAX_ENTRIES`` entries (the least recently used
go first).
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import os
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_write

log = logging.getLogger(__name__)
MAX_ENTRIES = 1000  # ~0.5 MB each
_META = "__cache_meta__"


def cache_root() -> Path:
    """The cache folder (``$SIMGEN_CACHE_DIR`` or ``~/.cache/simgen``)."""
    return Path(os.environ.get("SIMGEN_CACHE_DIR") or Path.home() / ".cache" / "simgen").expanduser()


def enabled() -> bool:
    """``SIMGEN_CACHE_DIR=off`` turns the disk cache off (builds still happen, in memory only)."""
    return os.environ.get("SIMGEN_CACHE_DIR", "").lower() not in ("off", "none", "0")


def _digest(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def entry_path(kind: str, key: dict) -> Path:
    """Where the entry of ``key`` (JSON-able) lives."""
    text = json.dumps(key, sort_keys=True)
    return cache_root() / kind / f"{hashlib.sha256(text.encode()).hexdigest()[:24]}.npz"


def load(kind: str, key: dict) -> dict[str, np.ndarray] | None:
    """The cached arrays of ``key``, or None when there is no usable entry (a damaged one is removed)."""
    if not enabled():
        return None
    path = entry_path(kind, key)
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(bytes(arrays.pop(_META)).decode())
        if meta.get("key") != json.loads(json.dumps(key, sort_keys=True)):
            raise ValueError("it holds another body")
        if meta.get("sha256") != _digest(arrays):
            raise ValueError("its checksum does not match")
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        log.warning("body cache: ignoring damaged entry %s (%s); rebuilding it", path, str(exc).splitlines()[0])
        path.unlink(missing_ok=True)
        return None
    try:
        os.utime(path)  # least recently used goes first when the cache is full
    except OSError:
        pass
    return arrays


def store(kind: str, key: dict, arrays: dict[str, np.ndarray]) -> Path | None:
    """Write an entry atomically; returns its path (None when the cache is off or the folder is not writable)."""
    if not enabled():
        return None
    path = entry_path(kind, key)
    meta = {"key": json.loads(json.dumps(key, sort_keys=True)), "sha256": _digest(arrays)}
    buf = io.BytesIO()
    np.savez(buf, **arrays, **{_META: np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)})
    try:
        atomic_write(path, buf.getvalue())
    except OSError as exc:
        log.warning("body cache: cannot write %s (%s); continuing without it", path, exc)
        return None
    _trim(path.parent)
    return path


def _trim(folder: Path) -> None:
    # Render workers share the folder: an entry listed here may be gone (another worker trimmed it) by the time
    # it is looked at.
    dated = []
    for p in folder.glob("*.npz"):
        try:
            dated.append((p.stat().st_mtime, p))
        except FileNotFoundError:
            continue
    if len(dated) <= MAX_ENTRIES:
        return
    dated.sort()
    for _, p in dated[: len(dated) - MAX_ENTRIES]:
        p.unlink(missing_ok=True)


def cached(kind: str, key: dict, build: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The arrays of ``key`` from the cache, or ``build()`` them and store them."""
    arrays = load(kind, key)
    if arrays is None:
        arrays = build()
        store(kind, key, arrays)
    return arrays
