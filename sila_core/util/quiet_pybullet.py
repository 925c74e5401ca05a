"""pybullet, imported with its build-time banner silenced.

pybullet's C extension prints "pybullet build time: ..." straight to the process's file
descriptors when it is first imported, past sys.stdout and sys.stderr; in a command that line
would make every error message two lines, and env worker processes would repeat it. Every SiLa
module takes pybullet from here, so the first import (later ones are cached) runs with file
descriptors 1 and 2 pointed at /dev/null.
"""

from __future__ import annotations

import contextlib
import os
import sys


def _import_quietly():  # noqa: ANN202 - the pybullet module
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    saved: list[tuple[int, int]] = []
    with contextlib.suppress(OSError, ValueError):
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            for fd in (1, 2):
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
        finally:
            os.close(devnull)
    try:
        import pybullet
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet


pybullet = _import_quietly()
