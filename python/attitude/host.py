"""Host, FilterInfo, ParamInfo and Filter: the C host API (attitude/host.h) in Python terms.

Conventions (those of the plugin ABI): quaternions Hamilton, scalar first (w, x, y, z), unit,
q_world_from_body; world frame ENU (or NED where the filter declares it); gyro rad/s, accelerometer m/s^2
(specific force, +g on the up axis at rest), magnetometer uT; times in s (floats) or, by name (t_ns), ns
(integers).

Single-sample calls take and return plain Python numbers and tuples; Filter.update_batch takes and returns
numpy arrays (numpy is imported there only).
"""

import ctypes
from collections import namedtuple

from . import abi
from ._capi import AtthInit, api, text
from .errors import AttitudeError, error_for

_PARAM_TYPES = {abi.ATT_PARAM_F64: "real", abi.ATT_PARAM_I64: "integer", abi.ATT_PARAM_BOOL: "bool",
                abi.ATT_PARAM_ENUM: "enum"}
_FRAMES = {"enu": abi.ATT_FRAME_ENU, "ned": abi.ATT_FRAME_NED}


def _raise(rc):
    """Raises the exception for a negative result `rc`, with atth_last_error()'s message."""
    a = api()
    raise error_for(rc, text(a.atth_last_error()) or "(no message)", text(a.atth_result_name(rc)))


def _check(rc):
    if rc < 0:
        _raise(rc)
    return rc


def _vec(values, n, what):
    if values is None:
        return None
    vals = [float(v) for v in values]
    if len(vals) != n:
        raise ValueError("%s: expected %d values, got %d" % (what, n, len(vals)))
    return (ctypes.c_double * n)(*vals)


def capability_names(caps):
    """The names of the capability bits of `caps`, e.g. ['gyro', 'accel', 'mag', 'realtime']."""
    return [name for bit, name in abi.CAPABILITY_NAMES.items() if caps & bit]


class ParamInfo(namedtuple("ParamInfo", "id key type flags count unit description min max default labels")):
    """One parameter of a filter: type is 'real', 'integer', 'bool' or 'enum'; default is a number (or a
    tuple for vectors); labels the enum's labels (None for other types)."""

    @property
    def runtime(self):
        """May be set after initialize()."""
        return bool(self.flags & abi.ATT_PF_RUNTIME)

    @property
    def read_only(self):
        return bool(self.flags & abi.ATT_PF_READONLY)


class FilterInfo(namedtuple("FilterInfo", "id name version vendor description capabilities file params")):
    """A filter a plugin provides (copied from its descriptor)."""

    @property
    def capability_names(self):
        return capability_names(self.capabilities)

    def param(self, key):
        """The ParamInfo of `key`; KeyError if there is none."""
        for p in self.params:
            if p.key == key:
                return p
        raise KeyError("filter '%s' has no parameter '%s' (it has: %s)"
                       % (self.id, key, ", ".join(p.key for p in self.params)))


def _info(desc_ptr, file=None):
    d = desc_ptr.contents
    params = []
    for i in range(d.param_count):
        p = d.params[i]
        default = [p.default_value[k] for k in range(p.count)]
        labels = None
        if p.type == abi.ATT_PARAM_ENUM and p.enum_labels:
            labels = []
            while p.enum_labels[len(labels)] is not None:
                labels.append(text(p.enum_labels[len(labels)]))
            labels = tuple(labels)
        params.append(ParamInfo(p.id, text(p.key), _PARAM_TYPES.get(p.type, str(p.type)), p.flags, p.count,
                                text(p.unit), text(p.description), p.min_value, p.max_value,
                                default[0] if p.count == 1 else tuple(default), labels))
    return FilterInfo(text(d.id), text(d.name), text(d.version), text(d.vendor), text(d.description),
                      int(d.capabilities), file, tuple(params))


def version():
    """The library's project version, e.g. '0.1.0'."""
    return text(api().atth_version_string())


def library_path():
    """The libattitude_host file in use."""
    return api().path


def default_plugin_dir():
    """The folder of installed plugins the library searches last."""
    return text(api().atth_default_plugin_dir())


class Host:
    """A set of loaded plugin files and the filters they provide.

    Host() searches like the `attitude` program: `plugin_path` (a folder, a list of folders or a
    ':'-separated string) first, then ATTITUDE_PLUGIN_PATH, then the installed plugin folder.
    Host.open_file(path) loads one plugin file. Files the loader rejects are listed in .problems.
    """

    def __init__(self, plugin_path=None, _file=None):
        a = api()
        self._a = a
        self._h = ctypes.c_void_p()
        if _file is not None:
            rc = a.atth_open_file(str(_file).encode(), ctypes.byref(self._h))
        else:
            if plugin_path is None:
                folders = None
            elif isinstance(plugin_path, (list, tuple)):
                folders = ":".join(str(p) for p in plugin_path).encode()
            else:
                folders = str(plugin_path).encode()
            rc = a.atth_open(folders, ctypes.byref(self._h))
        _check(rc)

    @classmethod
    def open_file(cls, path):
        """A host holding the filters of the one plugin file `path` (LoadError if it is rejected)."""
        return cls(_file=path)

    def close(self):
        if getattr(self, "_h", None) and self._h.value:
            self._a.atth_close(self._h)
            self._h = ctypes.c_void_p()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if not self._h.value:
            raise AttitudeError("the host is closed")
        return self._h

    @property
    def problems(self):
        """The loader's messages about rejected files and duplicate filter ids."""
        h = self._handle()
        return [text(self._a.atth_problem(h, i)) for i in range(self._a.atth_problem_count(h))]

    @property
    def filters(self):
        """Every filter found, as FilterInfo."""
        h = self._handle()
        return [_info(self._a.atth_filter_desc_at(h, i), text(self._a.atth_filter_file_at(h, i)))
                for i in range(self._a.atth_filter_count(h))]

    def filter(self, filter_id):
        """The FilterInfo of `filter_id` (exact, or the part after the last '.'); NotFoundError (with
        suggestions) if there is none."""
        h = self._handle()
        d = self._a.atth_find_filter(h, str(filter_id).encode())
        if not d:
            raise error_for(abi.ATTH_E_NOT_FOUND, text(self._a.atth_last_error()) or "no filter '%s'" % filter_id)
        for i in range(self._a.atth_filter_count(h)):
            if ctypes.addressof(self._a.atth_filter_desc_at(h, i).contents) == ctypes.addressof(d.contents):
                return _info(d, text(self._a.atth_filter_file_at(h, i)))
        return _info(d)

    def create(self, filter_id, frame="enu", rate_hz=0.0, params=None):
        """A new Filter instance of `filter_id` in world frame 'enu' or 'ned', with `params` (a dict of
        key -> value, see Filter.set) applied on top of the defaults."""
        if frame not in _FRAMES:
            raise ValueError("frame must be 'enu' or 'ned', not %r" % (frame,))
        out = ctypes.c_void_p()
        _check(self._a.atth_filter_create(self._handle(), str(filter_id).encode(), _FRAMES[frame], float(rate_hz),
                                          ctypes.byref(out)))
        f = Filter(self._a, out, frame)
        for k, v in (params or {}).items():
            f.set(k, v)
        return f


Output = namedtuple("Output", "t_ns status q gyro_bias covariance ignored")
Output.__doc__ = """The estimate after one sample: q (w, x, y, z) or None while the filter has none, gyro_bias
(3) and covariance (9, row-major, rad^2) or None when the filter does not output them, status the ATT_ST_*
bits, ignored True when the filter could use nothing in the sample (ATT_W_SAMPLE_IGNORED)."""

BatchOutput = namedtuple("BatchOutput", "q status gyro_bias covariance")
BatchOutput.__doc__ = """Estimates after each of N samples: q (N, 4) with NaN rows where the filter had no
attitude, status (N,) uint32 ATT_ST_* bits; gyro_bias (N, 3) and covariance (N, 3, 3) when asked for (NaN
where the filter output none), else None."""


class Filter:
    """One filter instance. Made by Host.create(); lives on after the Host is closed."""

    def __init__(self, a, handle, frame):
        self._a = a
        self._f = handle
        self.frame = frame
        self.info = _info(a.atth_filter_desc(handle))

    def close(self):
        if getattr(self, "_f", None) and self._f.value:
            self._a.atth_filter_destroy(self._f)
            self._f = ctypes.c_void_p()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if not self._f.value:
            raise AttitudeError("the filter is closed")
        return self._f

    @property
    def id(self):
        return self.info.id

    # --- Parameters ---------------------------------------------------------------------------------

    def set(self, key, value):
        """Sets parameter `key`: a number, True/False for booleans, a label (str) for enumerations, a
        sequence for vector parameters, or any text as a graph file writes it (str)."""
        k = str(key).encode()
        if isinstance(value, str):
            rc = self._a.atth_filter_set_text(self._handle(), k, value.encode())
        elif isinstance(value, bool):
            rc = self._a.atth_filter_set(self._handle(), k, 1.0 if value else 0.0)
        elif hasattr(value, "__len__") or hasattr(value, "__iter__"):
            vals = [float(v) for v in value]
            rc = self._a.atth_filter_set_values(self._handle(), k, (ctypes.c_double * max(1, len(vals)))(*vals),
                                                len(vals))
        else:
            rc = self._a.atth_filter_set(self._handle(), k, float(value))
        _check(rc)

    def get(self, key):
        """Parameter `key`'s value: float (real), int (integer), bool, the label (enum), or a tuple of
        floats for vectors."""
        p = self.info.param(key) if any(x.key == key for x in self.info.params) else None
        cap = p.count if p else 64
        buf = (ctypes.c_double * cap)()
        count = ctypes.c_uint32()
        _check(self._a.atth_filter_get(self._handle(), str(key).encode(), buf, cap, ctypes.byref(count)))
        vals = [buf[i] for i in range(count.value)]
        if p is None or p.count != 1:
            return tuple(vals)
        v = vals[0]
        if p.type == "integer":
            return int(v)
        if p.type == "bool":
            return v != 0.0
        if p.type == "enum" and p.labels:
            return p.labels[int(v)]
        return v

    @property
    def params(self):
        """Every parameter's current value, by key."""
        return {p.key: self.get(p.key) for p in self.info.params}

    # --- Running ------------------------------------------------------------------------------------

    def initialize(self, q0=None, gyro_bias=None, covariance=None, mag_ref=None, gravity=None, t=None, t_ns=None):
        """(Re)starts the filter, keeping its parameters. Without q0 the filter initialises itself from the
        first samples. q0: (w, x, y, z) unit; gyro_bias: rad/s (3); covariance: 9 values or 3x3, rad^2;
        mag_ref: the world-frame field, uT (3); gravity: m/s^2; t (s) or t_ns: the time q0 refers to."""
        init = AtthInit()
        self._a.atth_init_defaults(ctypes.byref(init))
        if q0 is not None:
            init.valid |= abi.ATT_I_ATTITUDE
            init.q0[:] = list(_vec(q0, 4, "q0"))
        if gyro_bias is not None:
            init.valid |= abi.ATT_I_GYRO_BIAS
            init.gyro_bias[:] = list(_vec(gyro_bias, 3, "gyro_bias"))
        if covariance is not None:
            flat = [float(x) for row in covariance for x in (row if hasattr(row, "__iter__") else [row])]
            init.valid |= abi.ATT_I_COVARIANCE
            init.cov0[:] = list(_vec(flat, 9, "covariance"))
        if mag_ref is not None:
            init.valid |= abi.ATT_I_MAG_REF
            init.mag_ref[:] = list(_vec(mag_ref, 3, "mag_ref"))
        if gravity is not None:
            init.valid |= abi.ATT_I_GRAVITY
            init.gravity = float(gravity)
        if t is not None or t_ns is not None:
            init.valid |= abi.ATT_I_TIME
            init.t_ns = int(t_ns) if t_ns is not None else int(round(float(t) * 1e9))
        _check(self._a.atth_filter_init(self._handle(), ctypes.byref(init)))

    def update(self, t=None, gyro=None, accel=None, mag=None, flags=0, t_ns=None):
        """Processes one sample at time t (s) or t_ns (ns, int); absent sensors are None. flags: QSF bits
        (ATT_S_QSF_*) and optionally sensor bits (see atth_filter_push). Returns an Output."""
        f = self._handle()
        g, a, m = _vec(gyro, 3, "gyro"), _vec(accel, 3, "accel"), _vec(mag, 3, "mag")
        if t_ns is not None:
            rc = self._a.atth_filter_push(f, int(t_ns), g, a, m, int(flags))
        elif t is not None:
            rc = self._a.atth_filter_push_s(f, float(t), g, a, m, int(flags))
        else:
            raise ValueError("update: give the sample time, t (s) or t_ns (ns)")
        _check(rc)
        status, when = ctypes.c_uint32(), ctypes.c_int64()
        _check(self._a.atth_filter_status(f, ctypes.byref(status), ctypes.byref(when)))
        return Output(when.value, status.value, self.attitude, self.gyro_bias, self.covariance,
                      rc == abi.ATT_W_SAMPLE_IGNORED)

    def _estimate(self, fn, n):
        buf = (ctypes.c_double * n)()
        rc = fn(self._handle(), buf)
        if rc == abi.ATTH_E_NO_ESTIMATE:
            return None
        _check(rc)
        return tuple(buf)

    @property
    def attitude(self):
        """The attitude after the last sample (w, x, y, z), or None."""
        return self._estimate(self._a.atth_filter_attitude, 4)

    @property
    def gyro_bias(self):
        """The gyro bias estimate after the last sample (rad/s, body frame), or None."""
        return self._estimate(self._a.atth_filter_gyro_bias, 3)

    @property
    def covariance(self):
        """The attitude-error covariance after the last sample (9 values, row-major, rad^2), or None."""
        return self._estimate(self._a.atth_filter_covariance, 9)

    @property
    def status(self):
        """The ATT_ST_* bits of the last output, or None before the first sample."""
        s = ctypes.c_uint32()
        rc = self._a.atth_filter_status(self._handle(), ctypes.byref(s), None)
        if rc == abi.ATTH_E_NO_ESTIMATE:
            return None
        _check(rc)
        return s.value

    def update_batch(self, t=None, gyro=None, accel=None, mag=None, flags=None, time_unit=None, gyro_bias=False,
                     covariance=False, *, t_ns=None):
        """Processes N samples in order, exactly as N update() calls would.

        Times, one of: t (N,) in seconds, a float array; or t_ns= (N,) in nanoseconds, an integer array.
        An integer array passed as t is an error (TypeError), never read as nanoseconds: np.arange(10) is
        ambiguous. time_unit='s' or 'ns' states the unit of t explicitly instead (then any numeric dtype).
        gyro, accel, mag: (N, 3) arrays or None when absent; flags: None, one int for every sample, or (N,)
        ints. Returns a BatchOutput of numpy arrays. With gyro_bias / covariance True, their per-sample values
        are returned too: the C API's batch call (atth_filter_push_n) outputs only the attitude and status,
        so the samples then go through atth_filter_push one by one (slower, same result). On an error, the
        exception's .processed is the number of samples done before it.
        """
        import numpy as np

        if (t is None) == (t_ns is None):
            raise TypeError("update_batch: give the times as t (float seconds) or as t_ns (integer nanoseconds), "
                            "exactly one of them")
        if t_ns is not None:
            if time_unit not in (None, "ns"):
                raise ValueError("update_batch: t_ns is in nanoseconds; time_unit=%r contradicts it" % (time_unit,))
            tt = np.asarray(t_ns)
            if tt.size and tt.dtype.kind not in "iu":
                raise TypeError("t_ns: integer nanoseconds expected, got a %s array (float seconds go in t)" % tt.dtype)
            time_unit = "ns"
        else:
            tt = np.asarray(t)
            if time_unit is None:
                if tt.dtype.kind in "iu":
                    raise TypeError("t: an integer (%s) array is not taken as seconds: pass float seconds as t, "
                                    "integer nanoseconds as t_ns=, or say time_unit='s' or 'ns'" % tt.dtype)
                time_unit = "s"
        if tt.ndim != 1:
            raise ValueError("t: expected shape (N,), got %s" % (tt.shape,))
        n = tt.shape[0]
        if n >= 2 ** 32:
            raise ValueError("update_batch: at most 2^32 - 1 samples per call")
        if time_unit not in ("s", "ns"):
            raise ValueError("time_unit must be 's' or 'ns', not %r" % (time_unit,))
        if time_unit == "ns" and tt.dtype.kind in "iu" and n and int(np.max(np.abs(tt.astype(np.int64)))) > 2 ** 53:
            raise ValueError("t: nanosecond times beyond 2^53 are not exact as doubles")
        tt = np.ascontiguousarray(tt, dtype=np.float64)

        def vec3(x, what):
            if x is None:
                return None
            arr = np.ascontiguousarray(x, dtype=np.float64)
            if arr.shape != (n, 3):
                raise ValueError("%s: expected shape (%d, 3), got %s" % (what, n, arr.shape))
            return arr

        g, a, m = vec3(gyro, "gyro"), vec3(accel, "accel"), vec3(mag, "mag")
        fl = None
        if flags is not None:
            fl = np.ascontiguousarray(np.broadcast_to(np.asarray(flags, dtype=np.uint32), (n,)))
        q = np.full((n, 4), np.nan)
        status = np.zeros(n, dtype=np.uint32)
        bias = np.full((n, 3), np.nan) if gyro_bias else None
        cov = np.full((n, 3, 3), np.nan) if covariance else None
        dp = ctypes.POINTER(ctypes.c_double)
        up = ctypes.POINTER(ctypes.c_uint32)

        def ptr(arr, kind=dp):
            return None if arr is None else arr.ctypes.data_as(kind)

        f = self._handle()
        if not gyro_bias and not covariance:
            done = ctypes.c_uint32()
            rc = self._a.atth_filter_push_n(f, n, ptr(tt), abi.ATTH_TIME_NS if time_unit == "ns" else abi.ATTH_TIME_S,
                                            ptr(g), ptr(a), ptr(m), ptr(fl, up), ptr(q), ptr(status, up),
                                            ctypes.byref(done))
            if rc < 0:
                try:
                    _raise(rc)
                except AttitudeError as e:
                    e.processed = done.value
                    raise
            return BatchOutput(q, status, None, None)
        # Per sample, for the outputs push_n does not return.
        b3, c9, q4 = (ctypes.c_double * 3)(), (ctypes.c_double * 9)(), (ctypes.c_double * 4)()
        st = ctypes.c_uint32()
        bases = [None if x is None else x.ctypes.data for x in (g, a, m)]  # row i at base + 24 i bytes
        for i in range(n):
            gi, ai, mi = [None if b is None else ctypes.cast(b + 24 * i, dp) for b in bases]
            fi = int(fl[i]) if fl is not None else 0
            if time_unit == "ns":
                rc = self._a.atth_filter_push(f, int(tt[i]), gi, ai, mi, fi)
            else:
                rc = self._a.atth_filter_push_s(f, float(tt[i]), gi, ai, mi, fi)
            if rc < 0:
                try:
                    _raise(rc)
                except AttitudeError as e:
                    e.processed = i
                    raise
            if self._a.atth_filter_attitude(f, q4) == abi.ATT_OK:
                q[i] = q4[:]
            _check(self._a.atth_filter_status(f, ctypes.byref(st), None))
            status[i] = st.value
            if gyro_bias and self._a.atth_filter_gyro_bias(f, b3) == abi.ATT_OK:
                bias[i] = b3[:]
            if covariance and self._a.atth_filter_covariance(f, c9) == abi.ATT_OK:
                cov[i] = np.reshape(c9[:], (3, 3))
        return BatchOutput(q, status, bias, cov)
