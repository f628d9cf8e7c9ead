"""ROS 2 nodes of spacecraft_sim (installed as ``spacecraft_sim_nodes`` from the ``nodes/`` folder).

Importing this package fixes the PyPI ROS wheels' environment inside the process, never in the
user's shell: ``AMENT_PREFIX_PATH`` (unset by the wheels) defaults to the interpreter's prefix,
where the wheels put ``share/<pkg>/msg``.  The wheels' own re-exec of the interpreter (to set
``LD_LIBRARY_PATH``) happens before any of this code runs and is inherited by child processes.
"""

import os
import sys

if not os.environ.get("AMENT_PREFIX_PATH"):
    os.environ["AMENT_PREFIX_PATH"] = sys.prefix
