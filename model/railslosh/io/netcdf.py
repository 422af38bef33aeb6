"""Self-describing, atomically written NetCDF files."""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from railslosh.errors import OutputError
from railslosh.io.atomic import atomic_path, make_folder
from railslosh.memory import size

CONVENTIONS = "CF-1.10"
BULKY_CHUNK_ROWS = 1024  # rows (runs) per HDF5 chunk of a bulky variable
BULKY_MIN_RATIO = 2.0  # zlib for a bulky variable only if it shrinks a probe this much


def package_version() -> str:
    try:
        from importlib.metadata import version

        return version("railslosh")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def git_revision() -> str:
    """The git revision of the source tree, or 'unknown' outside a checkout."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_attrs(title: str, config: dict | None = None, history: str | None = None) -> dict:
    """CF-style global attributes; ``history`` says what made the file (default: the
    command line of this process)."""
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    if history is None:
        history = " ".join(Path(sys.argv[0]).name if i == 0 else a for i, a in enumerate(sys.argv))
    attrs = {
        "title": title,
        "Conventions": CONVENTIONS,
        "source": f"railslosh {package_version()} (git {git_revision()})",
        "history": f"{now} created by: {history}",
        "references": "Rail Damage Potentials of Sloshing Cargo (the paper this tool implements); "
        "docs/ of railslosh",
    }
    if config is not None:
        attrs["configuration"] = json.dumps(config, sort_keys=True, default=_jsonable)
    return attrs


def _jsonable(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def _clean_attrs(attrs: dict) -> dict:
    out = {}
    for k, v in attrs.items():
        if isinstance(v, bool | np.bool_):
            v = int(v)
        elif isinstance(v, list | tuple) and v and all(isinstance(x, str) for x in v):
            v = ", ".join(v)
        elif isinstance(v, dict):
            v = json.dumps(v, sort_keys=True, default=_jsonable)
        out[k] = v
    return out


def worth_compressing(values: np.ndarray, dtype=None) -> bool:
    """True if zlib (level 1, after HDF5's byte shuffle) shrinks the first
    :data:`BULKY_CHUNK_ROWS` rows of ``values`` (as ``dtype``) by :data:`BULKY_MIN_RATIO`."""
    import zlib

    block = np.ascontiguousarray(values[:BULKY_CHUNK_ROWS], dtype=dtype)
    if block.size == 0:
        return True
    shuffled = block.reshape(-1).view(np.uint8).reshape(-1, block.itemsize).T.tobytes()
    return len(zlib.compress(shuffled, 1)) * BULKY_MIN_RATIO < len(shuffled)


def write_netcdf(
    ds: xr.Dataset,
    path,
    *,
    title: str | None = None,
    config: dict | None = None,
    compress: bool = True,
    single_precision=(),
    bulky=(),
    history: str | None = None,
) -> Path:
    """Write ``ds`` to ``path`` atomically (temporary file in the same folder, then rename),
    with CF-style global attributes and zlib compression.  Variables named in
    ``single_precision`` are stored as float32 (bulky per-segment data; said in their
    ``comment``).  Variables named in ``bulky`` (damage profiles) are stored in HDF5 chunks of
    :data:`BULKY_CHUNK_ROWS` along their first dimension (a few rows are read without
    decompressing much), zlib-compressed only where zlib shrinks a probe of them by
    :data:`BULKY_MIN_RATIO` (:func:`worth_compressing`): zlib runs at ~30 MB/s on the float32
    profiles it shrinks by only a third, while raw data is written and read at disk speed.
    ``history`` names what made the file (e.g. a workflow rule); default: the command line."""
    path = Path(path)
    make_folder(path)
    ds = ds.copy()
    ds.attrs = _clean_attrs(
        {
            **ds.attrs,
            **provenance_attrs(title or ds.attrs.get("title", "railslosh result"), config, history),
        }
    )
    for name in list(ds.variables):
        ds[name].attrs = _clean_attrs(ds[name].attrs)
        if ds[name].dtype == bool:
            ds[name] = ds[name].astype("i1")
            ds[name].attrs.setdefault("flag_values", np.array([0, 1], dtype="i1"))
            ds[name].attrs.setdefault("flag_meanings", "false true")
    encoding = {}
    for name in ds.data_vars:
        enc = {}
        if name in bulky and ds[name].ndim > 0:
            first, *rest = ds[name].shape
            chunks = tuple(max(1, n) for n in (min(BULKY_CHUNK_ROWS, first), *rest))
            dtype = "f4" if name in single_precision and ds[name].dtype.kind == "f" else None
            pays = compress and worth_compressing(ds[name].values, dtype)
            enc.update(zlib=pays, shuffle=pays, chunksizes=chunks)
            if pays:
                enc["complevel"] = 1
        elif compress and ds[name].dtype.kind in "fiu" and ds[name].ndim > 0:
            enc.update(zlib=True, complevel=1)
        if name in single_precision and ds[name].dtype.kind == "f":
            enc["dtype"] = "f4"
            ds[name].attrs["comment"] = (
                "stored as float32 (7 significant digits); computed in float64"
            )
        if enc:
            encoding[name] = enc
    with atomic_path(path, suffix=".tmp") as tmp:
        try:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        except (RuntimeError, OSError) as exc:
            full = _disk_full(path, int(ds.nbytes))
            if full:
                raise OutputError(
                    f"{path.parent}: cannot write {path.name} there (No space left on device: "
                    f"{full}; the netCDF library said: {str(exc).splitlines()[0]})"
                ) from None
            raise
    return path


def _disk_full(path: Path, need: int) -> str | None:
    """What a failed write says about the disk: netCDF/HDF5 reports a full disk as
    ``NetCDF: HDF error`` only, so a write that fails with less free space in the folder
    than the data's size (or under 1 MiB) is named as a full disk; None otherwise."""
    import shutil

    try:
        free = shutil.disk_usage(path.parent).free
    except OSError:
        return None
    if free >= max(need, 1 << 20):
        return None
    return f"{size(free)} free, the data are {size(need)}"
