"""Give freed heap memory back to the operating system (glibc ``malloc_trim``).

glibc raises its mmap threshold dynamically once a large block is freed, so the next arrays
below that size (the tens-of-MB element-chunk temporaries of the assembly, a mesh reader's many
small objects) come from the heap and stay resident after they are freed. Calling
:func:`release` between the big phases (after assembly, before the factorization) keeps the
peak resident set close to the memory that is actually in use. A no-op where glibc is absent.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc


def release() -> bool:
    """Collect garbage and trim the heap; True if ``malloc_trim`` was available."""
    gc.collect()
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.malloc_trim(ctypes.c_size_t(0))
    except (OSError, AttributeError):  # pragma: no cover - non-glibc platforms
        return False
    return True
