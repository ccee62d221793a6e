"""ctypes declarations of the C host API (attitude/host.h, libattitude_host), and where to find it.

Nothing here is compiled: the library is the one the `attitude` program's build installs. It is looked
for, in order, at

1. the file (or folder holding it) named by the environment variable ATTITUDE_HOST_LIBRARY;
2. inside the package, in _native/lib/ (where `pip install ./python` puts the library, its plugins and the
   program);
3. next to this package and in the install prefix around it: this folder and each of its parent folders
   (up to five levels), each directly and in its lib/, lib64/ and lib/<multiarch>/ subfolders, so that a
   package installed as <prefix>/lib/python3/dist-packages/attitude finds <prefix>/lib/libattitude_host.so;
4. the system's library search path (ctypes.util.find_library("attitude_host")).

Struct layouts follow attitude/plugin.h (att_param_desc, att_filter_desc) and attitude/host.h
(atth_init); Host checks atth_init's against the library at load time (atth_init_defaults writes its
sizeof into .size).
"""

import ctypes
import ctypes.util
import glob
import os
import sysconfig

from . import abi

_NAME = "libattitude_host.so"


def _in(folder):
    """libattitude_host.so in `folder`, then its versioned names (a runtime-only install has no .so link)."""
    return [os.path.join(folder, _NAME)] + sorted(glob.glob(os.path.join(glob.escape(folder), _NAME + ".*")))


class AttParamDesc(ctypes.Structure):
    _fields_ = [
        ("id", ctypes.c_uint32),
        ("type", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("count", ctypes.c_uint32),
        ("key", ctypes.c_char_p),
        ("unit", ctypes.c_char_p),
        ("description", ctypes.c_char_p),
        ("min_value", ctypes.c_double),
        ("max_value", ctypes.c_double),
        ("default_value", ctypes.POINTER(ctypes.c_double)),
        ("enum_labels", ctypes.POINTER(ctypes.c_char_p)),
    ]


class AttFilterDesc(ctypes.Structure):
    _fields_ = [
        ("size", ctypes.c_uint32),
        ("param_count", ctypes.c_uint32),
        ("id", ctypes.c_char_p),
        ("name", ctypes.c_char_p),
        ("version", ctypes.c_char_p),
        ("vendor", ctypes.c_char_p),
        ("description", ctypes.c_char_p),
        ("capabilities", ctypes.c_uint64),
        ("params", ctypes.POINTER(AttParamDesc)),
    ]


class AtthInit(ctypes.Structure):
    _fields_ = [
        ("size", ctypes.c_uint32),
        ("valid", ctypes.c_uint32),
        ("t_ns", ctypes.c_int64),
        ("q0", ctypes.c_double * 4),
        ("gyro_bias", ctypes.c_double * 3),
        ("cov0", ctypes.c_double * 9),
        ("mag_ref", ctypes.c_double * 3),
        ("gravity", ctypes.c_double),
    ]


_u32, _i32, _i64, _dbl = ctypes.c_uint32, ctypes.c_int32, ctypes.c_int64, ctypes.c_double
_vp, _cp = ctypes.c_void_p, ctypes.c_char_p
_pd = ctypes.POINTER(ctypes.c_double)
_pu32 = ctypes.POINTER(ctypes.c_uint32)
_pdesc = ctypes.POINTER(AttFilterDesc)
_pparam = ctypes.POINTER(AttParamDesc)

# name: (restype, argtypes), exactly as in attitude/host.h.
_PROTOTYPES = {
    "atth_api_version": (_u32, []),
    "atth_version_string": (_cp, []),
    "atth_result_name": (_cp, [_i32]),
    "atth_last_error": (_cp, []),
    "atth_default_plugin_dir": (_cp, []),
    "atth_open": (_i32, [_cp, ctypes.POINTER(_vp)]),
    "atth_open_file": (_i32, [_cp, ctypes.POINTER(_vp)]),
    "atth_close": (None, [_vp]),
    "atth_problem_count": (_u32, [_vp]),
    "atth_problem": (_cp, [_vp, _u32]),
    "atth_filter_count": (_u32, [_vp]),
    "atth_filter_desc_at": (_pdesc, [_vp, _u32]),
    "atth_filter_file_at": (_cp, [_vp, _u32]),
    "atth_find_filter": (_pdesc, [_vp, _cp]),
    "atth_find_param": (_pparam, [_pdesc, _cp]),
    "atth_filter_create": (_i32, [_vp, _cp, _u32, _dbl, ctypes.POINTER(_vp)]),
    "atth_filter_destroy": (None, [_vp]),
    "atth_filter_desc": (_pdesc, [_vp]),
    "atth_filter_set": (_i32, [_vp, _cp, _dbl]),
    "atth_filter_set_values": (_i32, [_vp, _cp, _pd, _u32]),
    "atth_filter_set_text": (_i32, [_vp, _cp, _cp]),
    "atth_filter_get": (_i32, [_vp, _cp, _pd, _u32, _pu32]),
    "atth_init_defaults": (None, [ctypes.POINTER(AtthInit)]),
    "atth_filter_init": (_i32, [_vp, ctypes.POINTER(AtthInit)]),
    "atth_filter_push": (_i32, [_vp, _i64, _pd, _pd, _pd, _u32]),
    "atth_filter_push_s": (_i32, [_vp, _dbl, _pd, _pd, _pd, _u32]),
    "atth_filter_push_n": (_i32, [_vp, _u32, _pd, _u32, _pd, _pd, _pd, _pu32, _pd, _pu32, _pu32]),
    "atth_filter_attitude": (_i32, [_vp, _pd]),
    "atth_filter_gyro_bias": (_i32, [_vp, _pd]),
    "atth_filter_covariance": (_i32, [_vp, _pd]),
    "atth_filter_status": (_i32, [_vp, _pu32, ctypes.POINTER(_i64)]),
    # API version 2: recordings, metrics, graph runs.
    "atth_recording_read_broad": (_i32, [_cp, ctypes.POINTER(_vp)]),
    "atth_recording_read_tyrex": (_i32, [_cp, _cp, _cp, _dbl, ctypes.POINTER(_vp)]),
    "atth_recording_free": (None, [_vp]),
    "atth_recording_size": (ctypes.c_uint64, [_vp]),
    "atth_recording_name": (_cp, [_vp]),
    "atth_recording_rate_hz": (_dbl, [_vp]),
    "atth_recording_info_count": (_u32, [_vp]),
    "atth_recording_info_at": (_i32, [_vp, _u32, ctypes.POINTER(_cp), ctypes.POINTER(_cp)]),
    "atth_recording_copy": (_i32, [_vp, ctypes.POINTER(_i64), _pd, _pd, _pd, _pu32, _pd, ctypes.POINTER(ctypes.c_uint8)]),
    "atth_recording_output_rotation": (_i32, [_vp, _pd]),
    "atth_recording_reference": (_i32, [_vp, _pd, _pd]),
    "atth_metric_count": (_u32, []),
    "atth_metric_id": (_cp, [_u32]),
    "atth_metric_unit": (_cp, [_u32]),
    "atth_recording_score": (_i32, [_vp, _pd, ctypes.c_uint64, ctypes.c_int, _pd, _u32, ctypes.POINTER(ctypes.c_uint64)]),
    "atth_run_graph": (_i32, [_cp, _cp, _u32, ctypes.POINTER(_vp)]),
    "atth_free": (None, [_vp]),
}


def candidate_paths():
    """The files tried, in order (see the module docstring); the first that loads is used."""
    out = []
    env = os.environ.get("ATTITUDE_HOST_LIBRARY", "")
    if env:
        if os.path.isdir(env):
            out.extend(_in(env))
        else:
            out.append(env)
    multiarch = sysconfig.get_config_var("MULTIARCH") or ""
    subdirs = ["", "lib", "lib64"] + ([os.path.join("lib", multiarch)] if multiarch else [])
    d = os.path.dirname(os.path.abspath(__file__))
    # What `pip install ./python` puts inside the package (setup.py): _native/lib/libattitude_host.so, with
    # the plugins in _native/lib/attitude/plugins and the program in _native/bin.
    out.extend(_in(os.path.join(d, "_native", "lib")))
    for _ in range(6):
        for sub in subdirs:
            out.extend(_in(os.path.join(d, sub)))
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    return out


def _load():
    tried = []
    env = os.environ.get("ATTITUDE_HOST_LIBRARY", "")
    for path in candidate_paths():
        if not os.path.exists(path):
            tried.append(path)
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            if env and (path == env or os.path.dirname(path) == env):
                raise OSError("ATTITUDE_HOST_LIBRARY=%s: cannot load %s: %s" % (env, path, e)) from e
            tried.append("%s (%s)" % (path, e))
    system = ctypes.util.find_library("attitude_host")
    if system:
        try:
            return ctypes.CDLL(system), system
        except OSError as e:
            tried.append("%s (%s)" % (system, e))
    raise OSError(
        "libattitude_host not found: set ATTITUDE_HOST_LIBRARY to the library file (e.g. <build>/lib/"
        "libattitude_host.so) or install attitude; looked at %d places, the first: %s"
        % (len(tried), ", ".join(tried[:4])))


class _Api:
    """The loaded library with typed functions, created on first use."""

    def __init__(self):
        self.lib, self.path = _load()
        for name, (res, args) in _PROTOTYPES.items():
            fn = getattr(self.lib, name)
            fn.restype = res
            fn.argtypes = args
            setattr(self, name, fn)
        version = self.atth_api_version()
        if version < abi.ATTH_API_VERSION:
            raise OSError("%s: host API version %d, this package needs %d" % (self.path, version, abi.ATTH_API_VERSION))
        probe = AtthInit()
        self.atth_init_defaults(ctypes.byref(probe))
        if probe.size != ctypes.sizeof(AtthInit):
            raise OSError("%s: sizeof(atth_init) is %d in the library, %d here (mismatched host.h)"
                          % (self.path, probe.size, ctypes.sizeof(AtthInit)))


_api = None


def api():
    global _api
    if _api is None:
        _api = _Api()
    return _api


def text(b):
    return b.decode("utf-8", "replace") if b is not None else None
