"""A workflow job ends with the Snakemake that started it.

Killed with ``kill -9``, Snakemake cannot stop its jobs: they would run on, adopted by init,
and write results nobody waits for (and race with the jobs of the next run). Locally a job's
script is a child of the Snakemake process, so the job asks the kernel to send it SIGTERM when
its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)``), and SIGTERM ends it through the normal
exit path, so the atomic writers remove their temporary files. On a cluster the parent is the
job's own process on its node; cancelling those jobs is the scheduler's business.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys

PR_SET_PDEATHSIG = 1  #: from <linux/prctl.h>


def _exit_on_sigterm(signum, frame) -> None:
    sys.exit(128 + signum)  # SystemExit runs the finally blocks (temporary files removed)


def stop_with_parent() -> bool:
    """End this process (SIGTERM) when its parent dies; False where the kernel cannot
    (not Linux). Exits at once if the parent has already gone (adopted by init)."""
    if not sys.platform.startswith("linux"):
        return False
    parent = os.getppid()
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) != 0:
        return False
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    if os.getppid() != parent or parent == 1:  # the parent died before prctl took effect
        sys.exit(128 + signal.SIGTERM)
    return True
