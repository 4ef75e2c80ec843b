"""Trained models as files of plain arrays: no pickles, a JSON header, a SHA-256 over the arrays.

Shared by the stages that ship a model (the dictionary's forests, the axis SVM, the factor graph's
edge classifier): each names its format, version and arrays, and checks its own content.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from .errors import ModelError

__all__ = ["array_digest", "write_model", "read_model", "check_digest", "shipped_model_path"]


def array_digest(arrays: dict, scalars: dict | None = None) -> str:
    """SHA-256 over each array's name, dtype, shape and bytes (in the given order), then ``scalars`` as JSON."""
    h = hashlib.sha256()
    for name, value in arrays.items():
        arr = np.ascontiguousarray(value)
        h.update(name.encode())
        h.update(str(arr.dtype).encode())
        h.update(str(arr.shape).encode())
        h.update(arr.tobytes())
    if scalars:
        h.update(json.dumps(scalars, sort_keys=True).encode())
    return h.hexdigest()


def write_model(path: str | Path, header: dict, arrays: dict) -> Path:
    """Write ``arrays`` and the JSON ``header`` to a compressed ``.npz``, atomically (no half-written file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "wb") as fh:
        np.savez_compressed(fh, header=np.array(json.dumps(header)), **arrays)
    tmp.replace(path)
    return path


def read_model(path: str | Path, fmt: str, version: int, names: tuple, what: str) -> tuple[dict, dict]:
    """Read a file written by :func:`write_model`: its header and the arrays ``names``.

    Raises
    ------
    ModelError
        No file; not an ``.npz`` of plain arrays with a header (pickles are never loaded); another
        format than ``fmt``; another ``version``.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
            arrays = {k: z[k] for k in names}
    except FileNotFoundError as exc:
        raise ModelError(f"no model file at {path}") from exc
    except (KeyError, ValueError, TypeError, AttributeError, OSError, json.JSONDecodeError) as exc:
        raise ModelError(f"{path.name} is not a foldsense {what} file ({exc})") from exc
    if not isinstance(header, dict) or header.get("format") != fmt:
        raise ModelError(f"{path.name} is not a foldsense {what} file")
    if header.get("format_version") != version:
        raise ModelError(f"{path.name} has model format {header.get('format_version')}, this foldsense reads {version}")
    return header, arrays


def check_digest(path: str | Path, digest: str, header: dict) -> None:
    """Raise :class:`ModelError` unless ``digest`` (of the arrays as loaded) is the header's SHA-256."""
    if digest != header.get("sha256"):
        raise ModelError(f"{Path(path).name} does not match its recorded SHA-256: the file was changed")


def shipped_model_path(name: str, what: str, train_command: str) -> Path:
    """Path of a model file shipped in the package's ``data/``; a :class:`ModelError` naming the
    command that makes it when it is missing."""
    from importlib.resources import files

    path = Path(str(files("foldsense") / "data" / name))
    if not path.is_file():
        raise ModelError(f"no trained {what} ships with this installation; run `{train_command}`")
    return path
