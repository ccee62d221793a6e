# SPDX-License-Identifier: MIT
"""attitude: Python access to the attitude filter plugins, through the C host API (libattitude_host).

A ctypes binding (no compiled extension): the same plugins the `attitude` program runs, the same
operations as attitude/host.h. numpy is needed for Filter.update_batch only.

    import attitude
    host = attitude.Host()                      # the installed plugins (+ ATTITUDE_PLUGIN_PATH)
    for f in host.filters:
        print(f.id, f.name, f.capability_names, [p.key for p in f.params])
    mw = host.create("madgwick", params={"beta": 0.12, "zeta": 0.0})
    mw.initialize()
    out = mw.update(t=0.0, gyro=(0, 0, 0), accel=(0, 0, 9.81), mag=(0, 20, -40))
    res = mw.update_batch(t, gyro, accel, mag)  # numpy: t (N), gyro/accel/mag (N, 3) -> res.q (N, 4), res.status

Recordings, scores and whole graph runs (attitude.data): read_broad(), read_tyrex(), Recording.estimate(),
Recording.score(), run_graph(); `python -m attitude ...` runs the `attitude` program itself.

Times are float seconds (t) or, by name only, integer nanoseconds (t_ns); an integer array given as t is an
error (update_batch).

Errors raise AttitudeError subclasses whose message is the C API's (atth_last_error()). The library is
found through ATTITUDE_HOST_LIBRARY, next to this package, in the install prefix around it, or on the
system library path (see attitude._capi).
"""

__version__ = "0.1.0"  # the project's version (CMakeLists.txt); the library's is version()

from . import abi
from .data import Recording, RunResult, metric_ids, read_broad, read_tyrex, run_graph
from .errors import (AttitudeError, BadStateError, InternalError, InvalidArgumentError, LoadError, NoEstimateError,
                     NoMemoryError, NotFoundError, NumericError, OutOfRangeError, TimeOrderError, UnsupportedError)
from .host import (BatchOutput, Filter, FilterInfo, Host, Output, ParamInfo, capability_names, default_plugin_dir,
                   library_path, version)

__all__ = [
    "abi", "AttitudeError", "BadStateError", "InternalError", "InvalidArgumentError", "LoadError", "NoEstimateError",
    "NoMemoryError", "NotFoundError", "NumericError", "OutOfRangeError", "TimeOrderError", "UnsupportedError",
    "BatchOutput", "Filter", "FilterInfo", "Host", "Output", "ParamInfo", "capability_names", "default_plugin_dir",
    "library_path", "version", "Recording", "RunResult", "metric_ids", "read_broad", "read_tyrex", "run_graph",
    "__version__",
]
