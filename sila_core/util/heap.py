"""Keep a learner's freed memory mapped, so that the next gradient step reuses its pages.

glibc's malloc serves a block above its mmap threshold (128 KiB at first, rising to the largest
mapped block freed) from a fresh mapping, and gives the heap's free top back to the OS once it
exceeds the trim threshold (twice the mmap threshold). A learner allocates and frees the same
megabytes of activations and gradients every step, so it touches new pages every step, and
their page faults can cost as much as the kernels that fill them (SAC's compiled gradient
step, docs/results.md). Fixed thresholds keep those pages in the heap. The cost is that a
training process keeps its peak heap until it exits.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3  # glibc's malloc.h
MMAP_THRESHOLD = 32 << 20  # glibc's largest (HEAP_MAX_SIZE / 2 on 64-bit); replay buffers stay mapped
TRIM_THRESHOLD = 512 << 20
TOP_PAD = 16 << 20

_applied: bool | None = None


def _libc() -> ctypes.CDLL | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
    except OSError:
        return None
    # musl and other C libraries have no mallopt, or one that ignores these options.
    return libc if hasattr(libc, "mallopt") and hasattr(libc, "gnu_get_libc_version") else None


def keep_freed_memory() -> bool:
    """Set glibc's mmap and trim thresholds for this process (once); False where there is no glibc."""
    global _applied
    if _applied is None:
        libc = _libc()
        _applied = libc is not None and all(
            libc.mallopt(option, value) == 1
            for option, value in ((_M_MMAP_THRESHOLD, MMAP_THRESHOLD), (_M_TRIM_THRESHOLD, TRIM_THRESHOLD),
                                  (_M_TOP_PAD, TOP_PAD)))
    return _applied
