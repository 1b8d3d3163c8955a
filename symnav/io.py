"""Atomic file output: a result file is either complete or absent, never half-written; and output folders that
are never silently shared by two runs (:func:`claim_output_dir`)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from symnav.errors import SymnavError

# the process's umask, read once (reading it means setting it): the mode a plain open() would give a new file
_UMASK = os.umask(0)
os.umask(_UMASK)


def ensure_writable_dir(path: str | Path) -> Path:
    """Create ``path`` if needed and check that files can be written in it."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".probe-"):
            pass
    except OSError as exc:
        raise SymnavError(
            f"output folder '{path}' cannot be written ({exc.strerror or exc}); choose a writable output folder."
        ) from None
    return path


RUN_MARKER = ".symnav-run.json"  # in every output folder: the run that wrote there (see claim_output_dir)


class FolderHeld(SymnavError):
    """An output folder that holds another run (:func:`claim_output_dir`); ``role`` names the folder's option."""

    def __init__(self, path: Path, role: str, what: str):
        self.path, self.role, self.what = path, role, what
        super().__init__(f"output folder '{path}' holds {what}; choose another folder, or claim it with force=True "
                         "to replace that run.")

    def sentence(self) -> str:
        """The command line's sentence, naming its options."""
        return f"--{self.role} '{self.path}' holds {self.what}; choose another folder, or pass --force to replace it."


@contextmanager
def claim_output_dir(path: str | Path, run: dict, *, force: bool = False, role: str = "out",
                     fresh: bool = False) -> Iterator[Path]:
    """``with claim_output_dir(out, run) as out:`` makes ``out`` the output folder of ``run`` for the block that
    writes into it, or refuses it, before the block starts, if it holds another run.

    ``run`` is the identity of the run, a JSON-ready dict: the command (``"command": "explore"``) and every setting
    that changes what it writes (scene, policy, seed, ...). A folder is free when it does not exist, holds nothing
    (but hidden files), or holds this same run, so that the same command again redoes (or resumes) its own run. A
    folder that holds another run, or files that no symnav run wrote, is refused with :class:`FolderHeld` (the
    command line names the option ``--ROLE`` and ``--force`` in its sentence); with ``force`` the new run's files
    overwrite the old run's of the same name; with ``fresh`` the folder is emptied before the block (for a writer
    that starts its folder itself, as the ROS 2 bag writer does). When the block ends, ``run`` is kept in
    ``out/.symnav-run.json``; when it raises, a folder it made is removed again if it is still empty, so that a
    failed run leaves nothing, and a folder it wrote into is kept as its run's, so that the same command again
    redoes it. Every command that writes an output folder (``explore --out`` and ``--record``, ``replay``, ``data
    export-rosmap``) claims it with this function, before it computes anything.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise SymnavError(f"output folder '{path}' is a file, not a folder; give a folder path.")
    marker = path / RUN_MARKER
    held = [p.name for p in path.iterdir() if not p.name.startswith(".")] if path.is_dir() else []
    stored = _read_marker(marker)
    if held and stored != run and not force:
        what = (f"another run ({_describe(stored)})" if stored is not None
                else f"files that no symnav run wrote there ({', '.join(sorted(held)[:3])})")
        raise FolderHeld(path, role, what)
    made = not path.exists()
    ensure_writable_dir(path)
    if fresh:
        for old in path.iterdir():
            shutil.rmtree(old) if old.is_dir() else old.unlink()
    try:
        yield path
    except BaseException:
        if path.is_dir() and made and not any(path.iterdir()):
            path.rmdir()
        elif path.is_dir() and any(not p.name.startswith(".") for p in path.iterdir()):
            atomic_write_json(marker, run)  # what the failed run left (a recording up to its last chunk) is its own
        raise
    atomic_write_json(marker, run)  # also when the block started the folder afresh


def _read_marker(marker: Path) -> dict | None:
    try:
        stored = json.loads(marker.read_text())
    except (OSError, ValueError):
        return None
    return stored if isinstance(stored, dict) else None


def _describe(run: dict) -> str:
    """A run's identity in a few words: its command and its first settings."""
    settings = [f"{key} {value}" for key, value in run.items() if key != "command" and not isinstance(value, dict)]
    return ", ".join([str(run.get("command", "a symnav command")), *settings[:4]])


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` on a temporary file beside ``path``, then rename it onto ``path``. The file gets
    the mode a plain ``open(path, "w")`` would give it (``mkstemp`` makes it private to its owner)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_UMASK)
        os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)
    return path


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    return atomic_write(path, lambda p: p.write_bytes(data))


def atomic_write_json(path: str | Path, obj: object) -> Path:
    return atomic_write_bytes(path, (json.dumps(obj, indent=1) + "\n").encode())


def sha256_file(path: str | Path) -> str:
    """The SHA-256 of a file, hex, read in blocks (weights files, the data sdist, a benchmark's weights.json)."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
