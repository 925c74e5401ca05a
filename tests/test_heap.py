"""keep_freed_memory: a learner's megabyte-sized blocks come from the heap, not fresh mappings."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from sila_core.util.heap import _libc

_PROBE = textwrap.dedent("""
    import ctypes
    from sila_core.util.heap import keep_freed_memory, _libc

    class MallInfo2(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in
                    ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]

    libc = _libc()
    libc.malloc.restype, libc.malloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    libc.mallinfo2.restype = MallInfo2

    def mapped_blocks_for(size):
        before = libc.mallinfo2().hblks
        block = libc.malloc(size)
        during = libc.mallinfo2().hblks
        libc.free(block)
        return during - before

    size = 8 << 20  # a few of SAC's activations
    print(mapped_blocks_for(size), keep_freed_memory(), mapped_blocks_for(size), keep_freed_memory())
""")


@pytest.mark.skipif(_libc() is None or not hasattr(_libc(), "mallinfo2"), reason="needs glibc 2.33+ (mallopt, mallinfo2)")
def test_megabyte_blocks_come_from_the_heap_once_set() -> None:
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True).stdout.split()
    # glibc's default maps an 8 MiB block of its own; with the thresholds set, the heap serves it.
    assert out == ["1", "True", "0", "True"]
