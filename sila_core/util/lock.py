"""One writer per folder: an OS lock (fcntl.flock) on a file inside the folder.

The kernel drops a flock when its process dies, however it dies, so a lock is never held by a
dead process; the lock file's text (PID, host) only names the holder. A clean release removes
the file, so a file that is still there when the lock is free was left by a killed writer: it is
taken over and `FolderLock.stale` says whose it was.

flock holds between processes on one machine's local disk. On a network filesystem (NFS, SMB,
some FUSE mounts) it may not hold across machines; see the README.
"""

from __future__ import annotations

import errno
import fcntl
import os
import socket
import warnings
from pathlib import Path

from sila_core.errors import SiLaError
from sila_core.util.io import make_folder, remove_created

LOCK_FILE = ".sila.lock"


class FolderLocked(SiLaError):
    """Another process is writing the folder."""


class FolderLock:
    """Hold `folder`'s lock for the life of the object (or a `with` block); the folder must exist."""

    def __init__(self, folder: str | Path, what: str = "folder") -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_FILE
        self.stale: str | None = None  # "PID 123 on host" of a killed writer whose lock was taken over
        self.created: Path | None = None  # set by claim_folder: the topmost folder it made
        self._fd: int | None = None
        self._acquire(what)

    def _acquire(self, what: str) -> None:
        for _ in range(100):  # retried only when a releasing holder removed the file under us
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = _read(fd)
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise SiLaError(f"{what} {self.folder}: cannot lock {self.path.name} "
                                    f"({exc.strerror or type(exc).__name__})") from None
                raise FolderLocked(f"{what} {self.folder}: in use by {holder or 'another process'}, "
                                   "expected one writer at a time (wait for it to finish, or use another folder)") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the file we locked was unlinked by its releasing holder: lock the new one
                os.close(fd)
                continue
            self.stale = _read(fd) or None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"PID {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
            self._fd = fd
            return
        raise SiLaError(f"{what} {self.folder}: could not take its lock {self.path.name}")

    def release(self) -> None:
        if self._fd is None:
            return
        # Unlink while still holding the lock: a waiter that opened the old file sees the inode
        # change and retries on a fresh one.
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> FolderLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def claim_folder(folder: str | Path, what: str) -> FolderLock:
    """Create `folder` (and missing parents) unless it exists, and take its lock. A lock left by a
    killed writer is taken over with a warning. On refusal, what this call created is removed."""
    created = make_folder(folder, what)
    try:
        lock = FolderLock(folder, what)
    except BaseException:
        remove_created(created)
        raise
    lock.created = created
    if lock.stale:
        warnings.warn(f"{what} {folder}: took over the lock left by {lock.stale} (that run was killed)", stacklevel=2)
    return lock


def _read(fd: int) -> str:
    try:
        return os.pread(fd, 200, 0).decode(errors="replace").strip()
    except OSError:
        return ""
