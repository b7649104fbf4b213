"""The results file: HDF5 layout, provenance, atomic writes, reading back.

Layout (documented in docs/results-format.md): root attributes say what made
the file; every dataset carries `unit` and `description` attributes;
`/summary` holds the scalar results as attributes. The file's first 512
bytes are an HDF5 user block, which HDF5 never parses: `sam` writes there the
SHA-256 of the rest of the file, and checks it before HDF5 opens the file, so
that a damaged file (a copy cut short, zeroed blocks) is refused at once
instead of read wrongly or hanging HDF5.
"""

import contextlib
import hashlib
import json
import os
import platform
import sys
import warnings
from datetime import datetime, timezone
from importlib.metadata import version
from pathlib import Path

import numpy as np

from sam_cli.version import __version__
from sam_cli.errors import Interrupted, UserError

FORMAT_VERSION = 1
USERBLOCK = 512
CHECKSUM_TAG = b"sam results, SHA-256 of the bytes after the first 512: "
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
CHECKSUM_SINCE = (0, 2)  # every file of sam 0.2 on carries the checksum (0.1 files of late 0.1 commits too)
PROVENANCE_KEYS = (
    "kind", "sam_format_version", "software_version", "spec_id", "seed", "created",
    "wall_seconds", "threads", "python_version", "numpy_version", "numba_version",
    "h5py_version", "hdf5_version", "platform", "host", "command", "shard_index", "shard_count", "shards",
)  # the chain of records, `provenance`, is printed apart (sam info)


def _missing_folders(folder):
    """The folders above a path that do not exist yet, deepest first, and the nearest one that does."""
    missing = []
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    return missing, folder


def check_output_path(path, force):
    """Fail early (before any work, creating nothing) if the results file cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise UserError(path, "output.path", "is a directory")
    if path.exists() and not force:
        raise UserError(path, "output.path", "file exists (use --force to overwrite)")
    _, existing = _missing_folders(path.parent)
    if not existing.is_dir():
        raise UserError(path, "output.path", f"cannot create folder: {existing} is a file")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UserError(path, "output.path", f"folder {existing} is not writable")


def make_folder(path):
    """Create the folders above `path`; returns those it created, deepest first."""
    missing, _ = _missing_folders(Path(path).parent)
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(path, "output.path", f"cannot create folder: {exc.strerror}") from None
    return missing


def remove_empty(folders):
    """Remove the folders sam created for a file it did not write (deepest first, only if empty)."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


@contextlib.contextmanager
def claimed(path):
    """Hold the results file `path` while a run computes and writes it: a second sam run to the same file
    is refused at once (an exclusive flock on the hidden .NAME.lock beside it, released however the run
    ends); folders made for it are removed again where the run leaves nothing in them."""
    import fcntl

    path = Path(path)
    made = make_folder(path)
    lock = path.with_name(f".{path.name}.lock")
    fd = os.open(lock, os.O_CREAT | os.O_RDWR, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        remove_empty(made)
        raise UserError(path, "output.path", "another sam run is writing this file now: wait for it to end, "
                                             "or give another -o") from None
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)
        remove_empty(made)


STEPS = ("run", "merge", "gather", "scaling")
RECORD_KEYS = {"step": str, "software": str, "version": str, "created": str, "host": str, "command": str,
               "inputs": list, "parameters": dict}
INPUT_KEYS = {"path": str, "sha256": str}


def record(step, inputs=(), **parameters):
    """One provenance record (docs/results-format.md, "Provenance chain"): the
    step, the software and version that made it, when, where and by which
    command, its inputs (path and SHA-256 of each file read: `inputs` holds
    paths, or (path, sha256) pairs) and its parameters."""
    files = []
    for item in inputs:
        path, digest = item if isinstance(item, tuple) else (item, input_digest(item))
        files.append(dict(path=str(path), sha256=digest))
    return dict(step=step, software="sam", version=__version__,
                created=datetime.now(timezone.utc).isoformat(timespec="seconds"), host=platform.node(),
                command=" ".join(sys.argv), inputs=files, parameters=parameters)


def input_digest(path):
    """SHA-256 of an input file: of a sam file's bytes after its user block (what
    that block records, `file_digest`), of any other file's bytes (a spec)."""
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK + len(HDF5_SIGNATURE))
    return file_digest(path, USERBLOCK if head[USERBLOCK:] == HDF5_SIGNATURE else 0)


def chain_of(root):
    """The provenance records a file's root attributes hold ([] for a file written before the chain)."""
    text = root.get("provenance")
    return json.loads(text) if isinstance(text, str) and text else []


def with_chain(attrs, records):
    """Root attributes with the provenance chain `records` (a list) stored as JSON."""
    return {**attrs, "provenance": json.dumps(records, sort_keys=True)}


def check_chain(records):
    """The reasons (a list, empty if none) why `records` is not a provenance
    chain of the schema in docs/results-format.md."""
    problems = []
    if not isinstance(records, list) or not records:
        return ["not a non-empty list of records"]
    for k, rec in enumerate(records):
        if not isinstance(rec, dict):
            problems.append(f"record {k}: not an object")
            continue
        for key, kind in RECORD_KEYS.items():
            if not isinstance(rec.get(key), kind):
                problems.append(f"record {k}: {key} missing or not a {kind.__name__}")
        if set(rec) - set(RECORD_KEYS):
            problems.append(f"record {k}: unknown keys {sorted(set(rec) - set(RECORD_KEYS))}")
        if rec.get("step") not in STEPS:
            problems.append(f"record {k}: step {rec.get('step')!r} is not one of {', '.join(STEPS)}")
        for j, item in enumerate(rec.get("inputs") or []):
            if not (isinstance(item, dict) and set(item) == set(INPUT_KEYS)
                    and all(isinstance(item[key], kind) for key, kind in INPUT_KEYS.items())
                    and len(item["sha256"]) == 64):
                problems.append(f"record {k}: input {j} is not {{path, sha256}}")
    steps = [rec.get("step") for rec in records if isinstance(rec, dict)]
    order = [STEPS.index(step) for step in steps if step in STEPS]
    if order != sorted(order):
        problems.append(f"steps out of order: {' -> '.join(map(str, steps))} (runs first, then merge, gather, scaling)")
    return problems


def provenance(kind, spec, spec_toml, spec_id, wall_seconds, threads):
    """Root attributes: what produced the file, from what, and when."""
    import h5py

    return dict(
        kind=kind,
        sam_format_version=FORMAT_VERSION,
        software_version=__version__,
        spec_toml=spec_toml,
        spec_id=spec_id,
        seed=spec.seed,
        created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        wall_seconds=float(wall_seconds),
        threads=int(threads),
        python_version=platform.python_version(),
        numpy_version=np.__version__,
        numba_version=version("numba"),  # without importing numba
        h5py_version=h5py.__version__,
        hdf5_version=h5py.version.hdf5_version,
        platform=platform.platform(),
        host=platform.node(),
        command=" ".join(sys.argv),
    )


@contextlib.contextmanager
def replacing(path):
    """Write `path` atomically: yields a hidden temporary file in the same
    folder to write, renamed onto `path` when the block ends normally; any
    exception (or interruption) removes it and leaves `path` as it was."""
    path = Path(path)
    made = make_folder(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    done = False
    try:
        yield tmp
        os.replace(tmp, path)
        done = True
    finally:
        tmp.unlink(missing_ok=True)
        if not done:
            remove_empty(made)


def atomic_text(path, text):
    """Write a text file atomically."""
    with replacing(path) as tmp:
        tmp.write_text(text)


def _attr(value):
    return "" if value is None else value


def write_results(path, result, root_attrs, cancel=None):
    """Write a Result atomically: to a hidden temporary file in the same
    folder, flushed and synced, then renamed onto `path`. `cancel()`, when
    given, is asked before every dataset and before the rename; if it says
    True the write is abandoned (Interrupted). Any interruption leaves no
    file at `path` and removes the temporary one."""
    import h5py

    def check():
        if cancel is not None and cancel():
            raise Interrupted()

    with replacing(path) as tmp:
        with h5py.File(tmp, "w", userblock_size=USERBLOCK) as f:
            for key, value in root_attrs.items():
                f.attrs[key] = _attr(value)
            for name, ds in result.datasets.items():
                check()
                data = np.asarray(ds.data)
                kwargs = {}
                if data.dtype == object:
                    data = data.astype(h5py.string_dtype())
                elif ds.resizable or data.size > 4096:
                    kwargs = dict(compression="gzip", shuffle=True, chunks=True)
                    if ds.resizable:
                        kwargs["maxshape"] = (None,) * data.ndim
                d = f.create_dataset(name, data=data, **kwargs)
                d.attrs["unit"] = ds.unit
                d.attrs["description"] = ds.description
                for key, value in ds.attrs.items():
                    d.attrs[key] = _attr(value)
            summary = f.create_group("summary")
            for key, value in result.summary.items():
                summary.attrs[key] = _attr(value)
            f.flush()
        stamp_checksum(tmp)
        check()


def file_digest(path, start=USERBLOCK):
    """SHA-256 (hex) of a file's bytes from `start` on (default: after its user block)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        fh.seek(start)
        while chunk := fh.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def stamp_checksum(path):
    """Write the SHA-256 of the file after its user block into the user block, and sync."""
    header = CHECKSUM_TAG + file_digest(path).encode() + b"\n"
    with open(path, "r+b") as fh:
        fh.write(header.ljust(USERBLOCK, b"\0"))
        fh.flush()
        os.fsync(fh.fileno())


def stored_checksum(path):
    """The SHA-256 sam stored in the file's user block ('' where there is none), as written, not checked."""
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK)
    return head[len(CHECKSUM_TAG):].split(b"\n", 1)[0].decode("ascii", "replace") if head.startswith(CHECKSUM_TAG) else ""


def checksum_status(path):
    """'ok', 'differs', 'cleared' (the file has the user block sam writes its checksum into, without the
    checksum: zeroed or overwritten) or 'none' (no user block: written before sam's checksum, or not by sam)."""
    stored = stored_checksum(path)
    if not stored:
        with open(path, "rb") as fh:
            head = fh.read(USERBLOCK + len(HDF5_SIGNATURE))
        return "cleared" if head[USERBLOCK:].startswith(HDF5_SIGNATURE) else "none"
    return "ok" if stored == file_digest(path) else "differs"


class UncheckedFile(UserWarning):
    """A results file without sam's checksum (written before it): read, but nothing vouches for it."""


warnings.filterwarnings("always", category=UncheckedFile)  # every read says so, not only the first


def check_path(path):
    """Refuse (UserError) what is not a readable file, in one line."""
    path = Path(path)
    if path.is_dir():
        raise UserError(path, "", "is a directory, not a results file")
    if not path.is_file():
        raise UserError(path, "", "file not found")
    if not os.access(path, os.R_OK):
        raise UserError(path, "", "not readable (permission denied)")
    return path


def verify(path):
    """Refuse (UserError) a file whose checksum differs from the one sam wrote, or whose checksum block
    was cleared; returns checksum_status (read_info then judges a file with none by its version)."""
    status = checksum_status(check_path(path))
    if status == "differs":
        raise UserError(path, "", "damaged or changed since sam wrote it: its SHA-256 differs from the one "
                                  "stored in it (a copy cut short, a disk error, or an edit)")
    if status == "cleared":
        raise UserError(path, "", "its checksum block was cleared or overwritten (sam stores the SHA-256 of "
                                  "every file it writes there): its content cannot be vouched for")
    return status


def version_tuple(text):
    """(major, minor) of a version string like '0.2.0'; None where it is not one."""
    parts = str(text).split(".")
    try:
        return int(parts[0]), int(parts[1])
    except (ValueError, IndexError):
        return None


def unchecked(path, root):
    """A file without a checksum: refused where its own attributes name a version of sam that writes one;
    else read with a warning (UncheckedFile) naming it, every time."""
    version = root.get("software_version", "")
    known = version_tuple(version)
    if known is None or known >= CHECKSUM_SINCE:
        raise UserError(path, "", f"claims to be written by sam {version or '(no version)'}, which stores a "
                                  "checksum in every file, but has none: rewritten or edited outside sam")
    warnings.warn(UncheckedFile(f"{path}: written by sam {version}, before its files carried a checksum: "
                                "read without one"), stacklevel=3)


def _unreadable(path, exc):
    return UserError(path, "", f"cannot be read as a results file: {type(exc).__name__}: {exc}")


def read_results(path, check=True):
    """A results file read back: (root attributes, summary, {path: Dataset});
    with `check`, a file whose checksum differs is refused first."""
    import h5py

    from sam_cli.results import Dataset

    root, summary, _ = read_info(path, check)
    datasets = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            attrs = {k: _plain(v) for k, v in obj.attrs.items() if k not in ("unit", "description")}
            data = obj.asstr()[()] if h5py.check_string_dtype(obj.dtype) else obj[()]
            if h5py.check_string_dtype(obj.dtype):
                data = np.asarray(data, dtype=object)
            resizable = obj.maxshape is not None and None in obj.maxshape
            datasets[name] = Dataset(data, _plain(obj.attrs.get("unit", "")), _plain(obj.attrs.get("description", "")),
                                     attrs, resizable)

    try:
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    except (OSError, RuntimeError, KeyError, ValueError) as exc:  # damage that no checksum caught
        raise _unreadable(path, exc) from None
    return root, summary, datasets


def read_data(path, check=True):
    """read_results with the datasets as plain arrays: (root, summary, {path: array})."""
    root, summary, datasets = read_results(path, check)
    return root, summary, {name: ds.data for name, ds in datasets.items()}


def read_info(path, check=True):
    """Root attributes and summary of a sam results file (as Python values);
    with `check`, a file whose checksum differs is refused first."""
    import h5py

    path = Path(path)
    status = verify(path) if check else checksum_status(check_path(path))
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise UserError(path, "", "not an HDF5 file") from None
    try:
        with f:
            if "sam_format_version" not in f.attrs:
                raise UserError(path, "", "not a sam results file (no sam_format_version attribute)")
            root = {k: _plain(v) for k, v in f.attrs.items()}
            summary = {k: _plain(v) for k, v in f["summary"].attrs.items()} if "summary" in f else {}
            datasets = []
            f.visititems(lambda name, obj: datasets.append((name, obj.shape)) if isinstance(obj, h5py.Dataset) else None)
    except (OSError, RuntimeError, KeyError, ValueError) as exc:
        raise _unreadable(path, exc) from None
    if check and status == "none":
        unchecked(path, root)
    return root, summary, datasets


def _plain(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value
