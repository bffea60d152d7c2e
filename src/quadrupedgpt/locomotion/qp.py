"""proxsuite, loaded as its generic (SSE) build so that a QP's answer repeats bit for bit.

Where the CPU has AVX-512 or AVX2, ``import proxsuite`` loads a build for those instructions, and on
the MPC's QPs that build returns answers that differ at the 1e-12 level from one solve of the same QP to
the next (measured: the same episode run twice in one process parts after a few hundred physics
steps). A walking robot amplifies such differences into different episodes from the same seed, and the
answer also depended on which CPU ran it. The generic build repeats exactly and is as fast on these
small dense QPs. It is chosen by answering "no" to proxsuite's instruction-set probe while the package
loads; if proxsuite was imported before this module, whatever build it loaded stays, with a warning.
"""

from __future__ import annotations

import logging
import sys
import types

log = logging.getLogger(__name__)

_PROBE = "proxsuite.instructionset"


def _load_generic():
    if "proxsuite" in sys.modules:
        import proxsuite
    else:
        probe = types.ModuleType(_PROBE)
        probe.has_AVX512F = probe.has_AVX2 = lambda: False
        real = sys.modules.get(_PROBE)
        sys.modules[_PROBE] = probe
        try:
            import proxsuite
        finally:
            if real is None:
                sys.modules.pop(_PROBE, None)
            else:
                sys.modules[_PROBE] = real
    build = proxsuite.proxqp.__name__.split(".")[1]
    if build != "proxsuite_pywrap":
        log.warning("proxsuite was imported before quadrupedgpt and loaded its %s build, whose answers do not "
                    "repeat exactly: episodes from the same seed may differ. Import quadrupedgpt first.", build)
    return proxsuite, build


proxsuite, BUILD = _load_generic()
proxqp = proxsuite.proxqp
