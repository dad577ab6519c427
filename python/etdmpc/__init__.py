"""etdmpc: event-triggered distributed MPC of UAV formations, from Python.

The FHOCP library (Fhocp.load), every solver backend of the suite (solve) and Python optimisers as
backends (register_solver), the backend comparison (compare), scenarios and the steppable closed
loop (Scenario, ClosedLoop, fly). See docs/install.md, "From Python".
"""
import os as _os

from ._etdmpc import *  # noqa: F401,F403
from ._etdmpc import __version__, _set_resource_root

# Installed as <prefix>/lib/python3/dist-packages/etdmpc/: the data and tools are in
# <prefix>/share/etdmpc. (In a build tree the libraries know their source tree.)
_prefix = _os.path.abspath(_os.path.join(_os.path.dirname(__file__), *[_os.pardir] * 4))
if _os.path.isdir(_os.path.join(_prefix, "share", "etdmpc", "data")):
    _set_resource_root(_os.path.join(_prefix, "share", "etdmpc"))
