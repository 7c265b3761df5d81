"""rollsweep: vehicle rollover maps from Python (see rollsweep/__init__.pyi and help())."""

from .rollsweep import *  # noqa: F401,F403 (the engine's functions and classes)
from .rollsweep import __doc__, __version__  # noqa: F401

# `rollsweep.dask` (the optional extra `rollsweep[dask]`) is imported on demand.
