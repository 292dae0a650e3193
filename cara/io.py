"""Atomic file writing (a file is either its old self or complete, never half-written; a set
of files, :func:`write_file_set`, is either the old set or the new one, never a mix) and the
one YAML data parser of cara's own data files."""

from __future__ import annotations

import ctypes
import errno
import fnmatch
import io
import json
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_json",
    "atomic_write_npz",
    "atomic_write_figure",
    "json_bytes",
    "npz_bytes",
    "write_file_set",
    "load_yaml_data",
    "read_npz",
    "YAML_LOADER",
]


def _yaml_loader():
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


#: The safe YAML loader of cara's data files: libyaml's ``CSafeLoader`` where PyYAML was built
#: with it (same resolvers and results as ``yaml.SafeLoader``, about 8x faster), else
#: ``yaml.SafeLoader``. Configuration files (layouts, strategies, training configs, sweeps,
#: rule files) have their own reader, :mod:`cara.config`.
YAML_LOADER = _yaml_loader()


def load_yaml_data(text):
    """``yaml.safe_load`` of ``text`` (str or stream) with :data:`YAML_LOADER`; raises
    ``yaml.YAMLError`` on bad YAML, exactly as ``yaml.safe_load``."""
    import yaml

    return yaml.load(text, Loader=YAML_LOADER)


def read_npz(
    path: str | Path, error, *, what: str, expected: str, required: tuple[str, ...] = ()
) -> dict[str, np.ndarray]:
    """Every array of the NPZ file at ``path`` (``allow_pickle=False``), the one way cara reads
    its NPZ files (``zones.npz``, scenario files). ``error`` (a :class:`cara.errors.CaraError`
    class) naming the file when it cannot be read (``cannot read the <what>``, found: the
    reason) or lacks an array of ``required`` (``not a <what>``, key path: the array);
    ``expected`` says what the file should be."""
    import zipfile

    import numpy as np

    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise error(
            f"cannot read the {what}", file=path, found=str(exc), expected=expected
        ) from None
    for key in required:
        if key not in arrays:
            raise error(
                f"not a {what}", file=path, key_path=key, found=f"no {key} entry", expected=expected
            )
    return arrays


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp creates 0600 files; give the usual permissions (0666 less the umask)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_figure(path: str | Path, fig, dpi: int = 100) -> None:
    """Write a matplotlib figure as a PNG file (atomically) and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def json_bytes(obj) -> bytes:
    """cara's JSON files: indented, keys in order, no NaN/Infinity, a final newline."""
    return (json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n").encode("utf-8")


def atomic_write_json(path: str | Path, obj) -> None:
    atomic_write_bytes(path, json_bytes(obj))


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """Compressed NPZ bytes; arrays must not be object arrays (no pickle)."""
    import numpy as np  # here: cara.rules / cara.risk read YAML through this module without numpy

    buf = io.BytesIO()
    for k, v in arrays.items():
        if np.asarray(v).dtype == object:
            raise TypeError(f"array {k!r} has dtype object; cara never writes pickled arrays")
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def atomic_write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Compressed NPZ written atomically; arrays must not be object arrays (no pickle)."""
    atomic_write_bytes(path, npz_bytes(arrays))


# --------------------------------------------------------------------------- file sets

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``); False where
    the system or the file system does not offer it."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _stale_siblings(parent: Path, name: str) -> None:
    """Remove the hidden work folders (``.<name>.cara-<pid>-...``) that a killed run left
    beside ``name``; those of a run still alive stay."""
    pat = re.compile(rf"^\.{re.escape(name)}\.cara-(\d+)-(new|old)-")
    try:
        entries = list(parent.iterdir())
    except OSError:
        return
    for p in entries:
        m = pat.match(p.name)
        if m is None or not p.is_dir() or p.is_symlink():
            continue
        pid = int(m.group(1))
        if pid != os.getpid():
            try:
                os.kill(pid, 0)
                continue  # that run is still going
            except ProcessLookupError:
                pass
            except PermissionError:
                continue
        shutil.rmtree(p, ignore_errors=True)


def write_file_set(
    folder: str | Path, files: dict[str, bytes], *, owned: tuple[str, ...] = ()
) -> dict[str, Path]:
    """Write ``files`` ({file name: bytes}) into ``folder`` as one set: a reader sees either
    the folder as it was or with every new file, never new files beside old ones.

    The files are written (and fsync'ed) into a fresh hidden sibling folder
    (``.<name>.cara-<pid>-new-*``), which then replaces ``folder`` in one step
    (``renameat2(RENAME_EXCHANGE)`` where the system has it; else two renames, between which
    ``folder`` briefly does not exist). Other entries of an existing ``folder`` are carried
    over: files hard-linked into the new folder before the swap, sub-folders moved after it.
    Entries whose name matches one of the ``owned`` glob patterns belong to the set itself
    (files a run writes only sometimes, such as ``report.pdf``): they are not carried over,
    so a run that does not write one never leaves an earlier run's copy beside its own files.
    Work folders a killed run left behind are removed by the next run. Returns {name: path}.
    """
    folder = Path(os.path.abspath(folder))
    if folder.is_symlink():
        folder = folder.resolve()
    parent, name = folder.parent, folder.name
    parent.mkdir(parents=True, exist_ok=True)
    _stale_siblings(parent, name)
    tmp: Path | None = Path(tempfile.mkdtemp(prefix=f".{name}.cara-{os.getpid()}-new-", dir=parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
        subdirs = []
        if folder.is_dir():
            for entry in folder.iterdir():
                if entry.name in files or any(fnmatch.fnmatchcase(entry.name, p) for p in owned):
                    continue
                if entry.is_dir() and not entry.is_symlink():
                    subdirs.append(entry.name)
                    continue
                try:
                    os.link(entry, tmp / entry.name, follow_symlinks=False)
                except OSError:
                    shutil.copy2(entry, tmp / entry.name, follow_symlinks=False)
        for fname, data in files.items():
            target = tmp / fname
            with open(target, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(target, 0o666 & ~umask)
        _fsync_dir(tmp)
        if not folder.exists():
            try:
                os.rename(tmp, folder)
                tmp = None
            except OSError:
                if not folder.is_dir():
                    raise
        if tmp is not None:
            old = tmp.with_name(tmp.name.replace("-new-", "-old-", 1))
            if _exchange(tmp, folder):
                os.rename(tmp, old)  # tmp holds the previous set now
            else:
                os.rename(folder, old)
                os.rename(tmp, folder)
            tmp = None
            for sub in subdirs:
                try:
                    os.rename(old / sub, folder / sub)
                except OSError:
                    pass
            shutil.rmtree(old, ignore_errors=True)
        _fsync_dir(parent)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {fname: folder / fname for fname in files}
