"""The kernels the build starts talk over IPC, not TCP.

myst-nb executes each notebook through jupyter-cache and nbclient with nbclient's default
kernel manager, which connects to its kernel over local TCP ports; ipykernel 7 then logs
"Kernel is running over TCP without encryption" for every kernel, a line of noise per
notebook in the build's log (myst-nb takes no kernel manager or transport option). With
:func:`use_ipc` the kernel managers of this process connect over IPC sockets in Jupyter's
runtime folder instead (Linux and macOS): nothing is logged, and a kernel's real errors still
reach the log. Only the building process is affected.
"""


def use_ipc():
    """Make IPC the default transport of ``jupyter_client``'s kernel managers (this process)."""
    import jupyter_client.manager
    jupyter_client.manager.KernelManager.class_traits()["transport"].default_value = "ipc"


def setup(app):
    import os
    if os.name != "nt":                     # IPC sockets: not on Windows
        use_ipc()
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
