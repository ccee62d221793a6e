# SPDX-License-Identifier: MIT
"""`python -m attitude ARGS`: runs the `attitude` program with ARGS (run, merge, report, plugins, describe,
check-plugin), the one installed with this package (pip: inside it, in _native/bin), else the one beside the
library in use (<prefix>/bin), else `attitude` on PATH."""

import os
import shutil
import sys


def program():
    """The attitude program this package runs, or None."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, "_native", "bin", "attitude")]
    try:
        from ._capi import api

        lib_dir = os.path.dirname(api().path)
        candidates += [os.path.join(lib_dir, "..", "bin", "attitude"), os.path.join(lib_dir, "..", "..", "bin", "attitude")]
    except OSError:
        pass
    for c in candidates:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.normpath(c)
    return shutil.which("attitude")


def main(argv=None):
    exe = program()
    if exe is None:
        sys.stderr.write("error: the attitude program was not found (install the package with pip, or put attitude on PATH)\n")
        return 2
    args = list(sys.argv[1:] if argv is None else argv)
    sys.stdout.flush()
    os.execv(exe, [exe] + args)


if __name__ == "__main__":
    sys.exit(main())
