"""The kernels the build starts talk over IPC, not TCP.

myst-nb executes each notebook through jupyter-cache and nbclient, with nbclient's default
kernel manager, which connects to its kernel over local TCP ports; ipykernel 7 then logs
"Kernel is running over TCP without encryption" for every kernel, a line of noise per
notebook in the build's log (myst-nb takes no kernel manager or transport option). With
:func:`use_ipc`, nbclient's default kernel manager in this process is :class:`IPCKernelManager`:
it connects over IPC sockets in Jupyter's runtime folder (absolute paths, one set per
kernel, so a kernel started in the notebook's folder finds them), nothing is logged, and a
kernel's real errors still reach the log. Only the building process is affected.
"""

import os
import uuid

from jupyter_client import AsyncKernelManager
from traitlets import default


class IPCKernelManager(AsyncKernelManager):
    """An asynchronous kernel manager whose kernel listens on IPC sockets (absolute paths)."""

    @default("transport")
    def _transport_ipc(self):
        return "ipc"

    @default("ip")
    def _ip_absolute(self):
        from jupyter_core.paths import jupyter_runtime_dir
        folder = jupyter_runtime_dir()
        os.makedirs(folder, exist_ok=True)
        return os.path.join(folder, f"nmpc-teach-kernel-{uuid.uuid4().hex[:12]}-ipc")


def use_ipc():
    """Make :class:`IPCKernelManager` nbclient's default kernel manager (this process)."""
    import nbclient
    # the trait's dynamic default (traitlets looks the method up by this name)
    nbclient.NotebookClient._kernel_manager_class_default = lambda self: IPCKernelManager


def setup(app):
    if os.name != "nt":                     # IPC sockets: not on Windows
        use_ipc()
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
