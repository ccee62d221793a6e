# SPDX-License-Identifier: MIT
"""Recordings, scores and graph runs: the data as the `attitude` program reads it (C host API v2).

    import attitude
    rec = attitude.read_broad("datasets/broad/01_undisturbed_slow_rotation_A.mat")
    rec.info["license"], rec.info["citation"]      # the data set's licence and citation travel with it
    with attitude.Host() as host:
        f = host.create("madgwick", rate_hz=rec.rate_hz, params={"beta": 0.05})
        q = rec.estimate(f)                         # (N, 4), as a graph job runs an ungated filter
    print(rec.score(q))                             # {'n': ..., 'total_rmse': 2.46..., ...}: the metrics sink's
    result = attitude.run_graph("configs/broad.yaml", "/tmp/out")   # the whole program, tables included

Everything goes through libattitude_host (attitude/host.h): the readers, the smartphone pipeline's
calibration and alignment, and the metrics are the program's own, so the numbers are the program's.
numpy is needed here.
"""

import ctypes
import glob
import json
import os
from collections import namedtuple
from typing import Any, Dict, List

from . import abi
from ._capi import api, text
from .errors import error_for

RunResult = namedtuple("RunResult", "ok run tables output_dir problems")
RunResult.__doc__ = """What attitude.run_graph() did: ok (no failure), run (run.json as a dict: the jobs with their
scores, the recordings, the filters with every parameter as applied), tables ({name: {"title", "columns", "rows"}},
every table file of the output folder, name relative to it without .json), output_dir, problems (list of str)."""


def _raise(rc):
    a = api()
    raise error_for(rc, text(a.atth_last_error()) or "(no message)", text(a.atth_result_name(rc)))


def metric_ids() -> List[str]:
    """The metrics the program scores with, in the order Recording.score() returns them."""
    a = api()
    return [text(a.atth_metric_id(i)) for i in range(a.atth_metric_count())]


class Recording:
    """One recording as a graph input reads it, copied into numpy arrays (N samples):

    t_ns (N,) int64 ns; t (N,) float s; gyro, accel, mag (N, 3) rad/s, m/s^2, uT, NaN where the sample
    lacks the sensor; flags (N,) uint32 ATT_S_* bits (sensors present, quasi-static flags); truth (N, 4)
    q_world_from_body (w, x, y, z) in the ground truth's world frame, NaN where unknown; scored (N,) bool, the
    samples the metrics score; output_rotation (4,) applied on the left of estimates before scoring;
    mag_ref (3,) uT and gravity m/s^2 (None when the recording has no reference vectors); name, rate_hz,
    info (dict: dataset, license, citation, motion, device, ...).
    """

    def __init__(self, handle):
        import numpy as np

        a = api()
        self._a = a
        self._h = handle
        n = a.atth_recording_size(handle)
        self.name = text(a.atth_recording_name(handle))
        self.rate_hz = float(a.atth_recording_rate_hz(handle))
        self.info = {}
        for i in range(a.atth_recording_info_count(handle)):
            k, v = ctypes.c_char_p(), ctypes.c_char_p()
            if a.atth_recording_info_at(handle, i, ctypes.byref(k), ctypes.byref(v)) == abi.ATT_OK:
                self.info[text(k.value)] = text(v.value)
        self.t_ns = np.zeros(n, dtype=np.int64)
        self.gyro, self.accel, self.mag = (np.zeros((n, 3)) for _ in range(3))
        self.flags = np.zeros(n, dtype=np.uint32)
        self.truth = np.zeros((n, 4))
        scored = np.zeros(n, dtype=np.uint8)
        dp = ctypes.POINTER(ctypes.c_double)
        rc = a.atth_recording_copy(handle, self.t_ns.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
                                   self.gyro.ctypes.data_as(dp), self.accel.ctypes.data_as(dp),
                                   self.mag.ctypes.data_as(dp), self.flags.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32)),
                                   self.truth.ctypes.data_as(dp), scored.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)))
        if rc < 0:
            _raise(rc)
        self.scored = scored.astype(bool)
        q = (ctypes.c_double * 4)()
        a.atth_recording_output_rotation(handle, q)
        self.output_rotation = np.array(list(q))
        m, g = (ctypes.c_double * 3)(), ctypes.c_double()
        if a.atth_recording_reference(handle, m, ctypes.byref(g)) == abi.ATT_OK:
            self.mag_ref, self.gravity = np.array(list(m)), g.value
        else:
            self.mag_ref, self.gravity = None, None

    def __del__(self):
        h, self._h = getattr(self, "_h", None), None
        if h:
            try:
                self._a.atth_recording_free(h)
            except Exception:
                pass

    def __len__(self):
        return int(self.t_ns.shape[0])

    def __repr__(self):
        return "<attitude.Recording %s: %d samples, %g Hz, %s>" % (self.name, len(self), self.rate_hz,
                                                                  self.info.get("dataset", "?"))

    @property
    def t(self):
        """Times in seconds (t_ns * 1e-9)."""
        return self.t_ns * 1e-9

    def estimate(self, filter) -> Any:
        """Runs a Filter (from Host.create) over the recording as a graph job runs an ungated filter:
        initialised with the recording's reference vectors when it has them, every sample with its flags.
        Returns the (N, 4) attitudes in the filters' world frame (NaN before the first)."""
        if self.mag_ref is not None:
            filter.initialize(mag_ref=self.mag_ref, gravity=self.gravity)
        else:
            filter.initialize()
        # The sensor, quasi-static and held-reading bits (the device's own attitude, ATT_S_DEVICE_ATTITUDE, is not
        # passed through the host API).
        keep = (abi.ATT_S_GYRO | abi.ATT_S_ACCEL | abi.ATT_S_MAG | abi.ATT_S_QSF_KNOWN | abi.ATT_S_QSF_ACC |
                abi.ATT_S_QSF_MAG | abi.ATT_S_GYRO_HELD | abi.ATT_S_ACCEL_HELD | abi.ATT_S_MAG_HELD)
        return filter.update_batch(t_ns=self.t_ns, gyro=self.gyro, accel=self.accel, mag=self.mag,
                                   flags=self.flags & keep).q

    def score(self, q, remove_offset=False) -> Dict[str, Any]:
        """The program's metrics of estimates q (N, 4) (filters' world frame, NaN rows not scored) against the
        truth over the scored samples, exactly as a metrics sink (remove_offset: its remove_offset). A dict:
        'n' (samples scored) and every metric_ids() entry in degrees (NaN when nothing was scored)."""
        import numpy as np

        qq = np.ascontiguousarray(q, dtype=np.float64)
        if qq.shape != (len(self), 4):
            raise ValueError("q: expected shape (%d, 4), got %s" % (len(self), qq.shape))
        a = self._a
        count = a.atth_metric_count()
        values = (ctypes.c_double * count)()
        n = ctypes.c_uint64()
        rc = a.atth_recording_score(self._h, qq.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), len(self),
                                    1 if remove_offset else 0, values, count, ctypes.byref(n))
        if rc < 0:
            _raise(rc)
        out = {"n": int(n.value)}
        for i, mid in enumerate(metric_ids()):
            out[mid] = float(values[i])
        return out


def read_broad(path) -> Recording:
    """A BROAD trial (.mat, or .csv with its .meta.json) as a broad graph input reads it."""
    a = api()
    h = ctypes.c_void_p()
    rc = a.atth_recording_read_broad(os.fspath(path).encode(), ctypes.byref(h))
    if rc < 0:
        _raise(rc)
    return Recording(h)


def read_tyrex(root, wmm, name, rate_hz=100.0) -> Recording:
    """One smartphone-benchmark recording as a tyrex graph input builds it with its defaults: calibrated with
    the benchmark's calibration recordings, resampled at rate_hz, aligned with the motion-capture truth.
    root: the dataset folder (manifest.csv, android/, ios/, qualisys/); wmm: the folder of the WMM .COF
    files; name: the recording's name in the manifest."""
    a = api()
    h = ctypes.c_void_p()
    rc = a.atth_recording_read_tyrex(os.fspath(root).encode(), os.fspath(wmm).encode(), str(name).encode(),
                                     float(rate_hz), ctypes.byref(h))
    if rc < 0:
        _raise(rc)
    return Recording(h)


def _tables(folder):
    out = {}
    for p in sorted(glob.glob(os.path.join(glob.escape(folder), "**", "*.json"), recursive=True)):
        if os.path.basename(p) == "run.json" or ".tmp-" in os.path.basename(p):
            continue
        try:
            with open(p, encoding="utf-8") as fh:
                t = json.load(fh)
        except (OSError, ValueError):
            continue
        if isinstance(t, dict) and "columns" in t and "rows" in t:
            out[os.path.splitext(os.path.relpath(p, folder))[0]] = t
    return out


def run_graph(graph, output_dir=None, threads=0) -> RunResult:
    """Runs a graph file as `attitude run GRAPH -o output_dir -j threads` (output_dir None: results/<experiment>
    under the working folder), printing nothing. A graph that does not parse or resolve, or an output folder
    that cannot be written, raises InvalidArgumentError (nothing ran); a run with failures returns ok=False
    with the problems (every other job ran)."""
    a = api()
    out = ctypes.c_void_p()
    rc = a.atth_run_graph(os.fspath(graph).encode(), os.fspath(output_dir).encode() if output_dir else None,
                          int(threads), ctypes.byref(out))
    message = text(a.atth_last_error())
    if not out.value:
        _raise(rc)
    try:
        run = json.loads(ctypes.string_at(out.value).decode("utf-8"))
    finally:
        a.atth_free(out)
    folder = os.fspath(output_dir) if output_dir else os.path.join("results", run["experiment"])
    problems = list(run.get("problems", []))
    if rc < 0 and not problems:
        problems = [message]
    return RunResult(rc >= 0, run, _tables(folder), folder, problems)
