"""`sila-orchestrate view PATH`: open a recording, or every recording of a sweep, in the Rerun viewer.

PATH is a .rrd file, a folder of them, or a sweep folder (artifacts/<sweep>/, whose recordings
are in recordings/). Where no viewer can open (no DISPLAY or WAYLAND_DISPLAY on Linux, or the
viewer binary cannot start), it prints the `rerun` command to run on a machine that has one.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

NAME = "view"
HELP = "Open a recording (.rrd), or every recording of a sweep folder, in the Rerun viewer."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", help="a .rrd file, a folder of .rrd files, or a sweep folder (artifacts/<sweep>)")
    p.add_argument("--print-command", action="store_true", help="only print the viewer command, do not start it")


def viewer_binary() -> str | None:
    """The `rerun` viewer executable: on PATH, else beside this Python (an unactivated venv)."""
    found = shutil.which("rerun")
    if found:
        return found
    beside = Path(sys.executable).parent / "rerun"
    return str(beside) if beside.is_file() and os.access(beside, os.X_OK) else None


def has_display() -> bool:
    """Whether a native viewer window can open here. Only Linux/BSD need an X or Wayland server."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer_command(files: list[Path]) -> list[str]:
    return ["rerun", *(str(f) for f in files)]


def _print_instead(files: list[Path], why: str) -> None:
    cmd = shlex.join(viewer_command(files))
    web = shlex.join(["rerun", "--web-viewer", *(str(f) for f in files)])
    print(f"{why}; to view, run on a machine with a display:\n  {cmd}\n"
          f"or serve the web viewer here and open the URL it prints in a browser:\n  {web}")


def run(args: argparse.Namespace) -> int:
    from orchestrator.recordings import find_recordings  # rerun takes a second to import: only here

    files = find_recordings(args.path)
    if args.print_command:
        print(shlex.join(viewer_command(files)))
        return 0
    binary = viewer_binary()
    if not has_display():
        _print_instead(files, "no display (DISPLAY and WAYLAND_DISPLAY are unset)")
        return 0
    if binary is None:
        _print_instead(files, "the Rerun viewer (`rerun`, from rerun-sdk) is not on PATH")
        return 0
    try:
        # The viewer runs until its window closes; the files load into one viewer session.
        completed = subprocess.run([binary, *(str(f) for f in files)], check=False)
    except OSError as exc:
        _print_instead(files, f"the viewer could not start ({exc.strerror or exc})")
        return 0
    if completed.returncode != 0:
        _print_instead(files, f"the viewer exited with status {completed.returncode}")
    return completed.returncode
