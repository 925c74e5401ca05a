"""One atomic file write, one output-path check and one git-commit reader, for every file SiLa writes.

The output-path rule, the same for every command, checked before any work:
- missing parent folders are created, but only when the file is written (a command that fails
  first leaves none behind);
- a folder, a special file (FIFO, device, socket), the input itself, a place that cannot be
  written, or a suffix other than the format's is refused;
- an existing file is replaced only where the caller allows it (the CLI's --overwrite).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import stat
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[2]


def atomic_write(path: str | Path, write: Callable[[str], None]) -> Path:
    """Call `write(tmp)` on a temporary file beside `path`, then rename it over `path`.

    A reader, or a SIGKILL, never sees a half-written file: the rename is atomic on POSIX within
    one filesystem, and the temporary file is removed if `write` fails. The temporary name keeps
    the real suffix, since some writers (SB3's save, OpenCV's VideoWriter) choose a format by it
    or append their own.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)  # the output-path rule: missing folders are created
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _label(what: str, path: Path) -> str:
    return f"{what} {path}" if what else str(path)


def check_output_file(path: str | Path, what: str = "", suffixes: tuple[str, ...] = (), *, overwrite: bool = True,
                      inputs: tuple[str | Path, ...] = (), error: type[Exception] | None = None) -> Path:
    """Raise `error` (a SiLaError by default) with one line unless a file can be written at `path`
    under the output-path rule above; creates nothing (a probe file is made and removed)."""
    from sila_core.errors import SiLaError

    err = error or SiLaError
    path = Path(path)
    label = _label(what, path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        st = None  # a parent is a file: check_output_folder names it
    except OSError as exc:
        reason = "a symlink loop" if exc.errno == errno.ELOOP else exc.strerror or type(exc).__name__
        raise err(f"{label}: cannot be written ({reason})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise err(f"{label}: is a folder, expected a file name")
        if not stat.S_ISREG(st.st_mode):
            raise err(f"{label}: is a special file (FIFO, device or socket), expected a regular file name")
        for source in inputs:
            try:
                same = os.path.samefile(path, source)
            except OSError:
                same = False
            if same:
                raise err(f"{label}: is the input {source} itself, expected another file name")
        if not overwrite:
            raise err(f"{label}: exists, expected a new file name (or --overwrite to replace it)")
        if not os.access(path, os.W_OK):
            raise err(f"{label}: the existing file is not writable")
    if suffixes and path.suffix.lower() not in suffixes:
        raise err(f"{label}: expected a file name ending in {' or '.join(suffixes)}")
    check_output_folder(path.parent if str(path.parent) else Path("."), what or str(path), error=err, file=path)
    return path


def check_input_file(path: str | Path, expected: str, error: type[Exception] | None = None) -> Path:
    """Raise `error` with one line unless `path` is a regular file: not missing, not a folder, not
    a FIFO, device or socket (reading a FIFO would wait forever for a writer), not a symlink loop."""
    from sila_core.errors import SiLaError

    err = error or SiLaError
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        reason = "a symlink to nothing" if os.path.islink(path) else "no such file"
        raise err(f"{path}: {reason}, expected {expected}") from None
    except OSError as exc:  # a symlink loop, a name the OS refuses (too long), a file where a folder should be
        reason = "a symlink loop" if exc.errno == errno.ELOOP else exc.strerror or type(exc).__name__
        raise err(f"{path}: cannot be read ({reason}), expected {expected}") from None
    if stat.S_ISDIR(st.st_mode):
        raise err(f"{path}: is a folder, expected {expected}")
    if not stat.S_ISREG(st.st_mode):
        raise err(f"{path}: is a special file (FIFO, device or socket), expected {expected}")
    return path


def check_output_folder(folder: str | Path, what: str = "", *, error: type[Exception] | None = None,
                        file: Path | None = None) -> Path:
    """Raise `error` with one line unless `folder` is, or can be created as, a writable folder."""
    from sila_core.errors import SiLaError

    err = error or SiLaError
    folder = Path(folder)
    label = _label(what, file if file is not None else folder)
    probe = folder
    while True:
        try:
            st = os.stat(probe)
            break
        except FileNotFoundError:
            if probe.parent == probe:
                raise err(f"{label}: no folder of it exists") from None
            probe = probe.parent
        except NotADirectoryError:
            probe = probe.parent  # walk up to the file that stands where a folder should be
        except OSError as exc:
            reason = "a symlink loop" if exc.errno == errno.ELOOP else exc.strerror or type(exc).__name__
            raise err(f"{label}: cannot use folder {probe} ({reason})") from None
    if not stat.S_ISDIR(st.st_mode):
        raise err(f"{label}: {probe} is a file, expected a folder to write into")
    try:  # os.access says yes to root everywhere (even /proc): make and remove an empty folder
        os.rmdir(tempfile.mkdtemp(prefix=".sila-check-", dir=probe))
    except OSError as exc:
        raise err(f"{label}: cannot write in {probe} ({exc.strerror or type(exc).__name__})") from None
    return folder


def make_folder(folder: str | Path, what: str = "") -> Path | None:
    """Create `folder` and its missing parents. Returns the topmost folder this call created (for
    `remove_created` when the command then fails), or None when `folder` was there already: of two
    processes creating the same folder, only the one whose mkdir made it may remove it."""
    from sila_core.errors import SiLaError

    folder = Path(folder)
    top = folder
    while top.parent != top and not top.parent.exists():
        top = top.parent
    try:
        folder.mkdir(parents=True)
    except FileExistsError:
        return None
    except OSError as exc:
        raise SiLaError(f"{_label(what, folder)}: cannot create it ({exc.strerror or type(exc).__name__})") from None
    return top


def remove_created(top: Path | None) -> None:
    if top is not None:
        shutil.rmtree(top, ignore_errors=True)


def write_text(path: str | Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_json(path: str | Path, obj: Any) -> Path:
    return write_text(path, json.dumps(obj, indent=2, default=str) + "\n")


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def git_commit(mark_dirty: bool = False) -> str | None:
    """HEAD of the checkout SiLa runs from (None outside git); with `mark_dirty`, "-dirty" is
    appended when tracked files have uncommitted changes."""
    commit = _git("rev-parse", "HEAD") or None
    if commit and mark_dirty and git_dirty():
        commit += "-dirty"
    return commit


def git_dirty() -> bool | None:
    status = _git("status", "--porcelain", "--untracked-files=no")
    return None if status is None else bool(status)
