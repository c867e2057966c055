"""Give freed heap memory back to the operating system (glibc ``malloc_trim``).

glibc raises its mmap threshold dynamically once a large block is freed, so the next arrays
below that size (the tens-of-MB element-chunk temporaries of the assembly, a mesh reader's many
small objects) come from the heap and stay resident after they are freed. Calling
:func:`release` between the big phases (after assembly, before the factorization) keeps the
peak resident set close to the memory that is actually in use. A no-op where glibc is absent.
"""

from __future__ import annotations

import ctypes
import gc


def release() -> bool:
    """Collect garbage and trim the heap; True if ``malloc_trim`` was available.

    ``malloc_trim`` is looked up among the symbols already loaded into the process
    (``CDLL(None)``: glibc is always there on Linux), not by ``ctypes.util.find_library``,
    which runs ``ldconfig``/``gcc`` subprocesses on every call (a fork of the whole process,
    tens of ms at a few hundred MB of RSS)."""
    gc.collect()
    try:
        ctypes.CDLL(None).malloc_trim(ctypes.c_size_t(0))
    except (OSError, AttributeError):  # pragma: no cover - non-glibc platforms
        return False
    return True
