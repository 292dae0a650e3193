"""Atomic file writing (a file is either its old self or complete, never half-written) and the
one YAML data parser of cara's own data files."""

from __future__ import annotations

import io
import json
import os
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
    "load_yaml_data",
    "YAML_LOADER",
]


def _yaml_loader():
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


#: The safe YAML loader of cara's data files: libyaml's ``CSafeLoader`` where PyYAML was built
#: with it (same resolvers and results as ``yaml.SafeLoader``, about 8x faster), else
#: ``yaml.SafeLoader``. Layouts keep their own loader (``cara.layout.yamlsource``).
YAML_LOADER = _yaml_loader()


def load_yaml_data(text):
    """``yaml.safe_load`` of ``text`` (str or stream) with :data:`YAML_LOADER`; raises
    ``yaml.YAMLError`` on bad YAML, exactly as ``yaml.safe_load``."""
    import yaml

    return yaml.load(text, Loader=YAML_LOADER)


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


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | Path, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n")


def atomic_write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Compressed NPZ written atomically; arrays must not be object arrays (no pickle)."""
    import numpy as np  # here: cara.rules / cara.risk read YAML through this module without numpy

    buf = io.BytesIO()
    for k, v in arrays.items():
        if np.asarray(v).dtype == object:
            raise TypeError(f"array {k!r} has dtype object; cara never writes pickled arrays")
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())
