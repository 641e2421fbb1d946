"""Quiets the GPU adapter probe (see the library's `eval::quiet_adapter_probe`).

Mesa's Vulkan device-selection layer connects to a Wayland display while wgpu lists the
adapters, and libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the
environment." when that variable is unset or not absolute. Before the first probe, such a
variable is set to a new private directory (removed at exit); a valid one is left alone.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

_done = False


def quiet_adapter_probe() -> None:
    """Sets XDG_RUNTIME_DIR to a private directory when it is unset or not absolute."""
    global _done
    if _done:
        return
    _done = True
    value = os.environ.get("XDG_RUNTIME_DIR")
    if value and os.path.isabs(value):
        return
    try:
        directory = tempfile.mkdtemp(prefix="trajswarm-runtime-")  # mode 0700
    except OSError:
        return
    os.environ["XDG_RUNTIME_DIR"] = directory
    atexit.register(shutil.rmtree, directory, True)
