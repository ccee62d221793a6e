"""The Python binding over libattitude_host: listing, parameters of every type, single samples and numpy
arrays, and every error raised as a Python exception carrying the C API's message."""

import ctypes.util
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import attitude
from attitude import abi
from attitude._capi import api

import support


def constant_rate(n, rate_hz, omega):
    """n samples at rate_hz turning at the constant body rate omega (rad/s); t in ns."""
    t_ns = np.arange(n, dtype=np.int64) * int(round(1e9 / rate_hz))
    return t_ns, np.tile(np.asarray(omega, dtype=float), (n, 1))


class Library(unittest.TestCase):
    def test_versions_and_paths(self):
        self.assertEqual(api().atth_api_version(), abi.ATTH_API_VERSION)
        if support.PROJECT_VERSION:
            self.assertEqual(attitude.version(), support.PROJECT_VERSION)
        self.assertTrue(os.path.isfile(attitude.library_path()))
        if support.PLUGIN_DIR:
            self.assertEqual(os.path.realpath(attitude.default_plugin_dir()), os.path.realpath(support.PLUGIN_DIR))

    def test_found_in_the_install_prefix_around_the_package(self):
        # The layout an install gives: <prefix>/lib/python3/dist-packages/attitude and <prefix>/lib/
        # libattitude_host.so.0 (no unversioned link, as a runtime-only package has), found with no variable.
        with tempfile.TemporaryDirectory() as prefix:
            pkg = os.path.join(prefix, "lib", "python3", "dist-packages")
            shutil.copytree(os.path.dirname(attitude.__file__), os.path.join(pkg, "attitude"),
                            ignore=shutil.ignore_patterns("__pycache__"))
            lib = os.path.join(prefix, "lib", "libattitude_host.so.0")
            shutil.copy(os.path.realpath(attitude.library_path()), lib)
            env = {k: v for k, v in os.environ.items() if k not in ("ATTITUDE_HOST_LIBRARY", "PYTHONPATH")}
            env["PYTHONPATH"] = pkg
            p = subprocess.run([sys.executable, "-c", "import attitude; print(attitude.library_path()); "
                                "print(attitude.version())"], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, universal_newlines=True, check=False)
            self.assertEqual(p.returncode, 0, p.stdout)
            self.assertEqual(p.stdout.split()[0], lib)
            # Without any library: an OSError naming the variable to set (unless one is installed system-wide).
            if ctypes.util.find_library("attitude_host"):
                return
            os.remove(lib)
            env["LD_LIBRARY_PATH"] = ""
            p = subprocess.run([sys.executable, "-c", "import attitude; attitude.Host()"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, check=False)
            self.assertNotEqual(p.returncode, 0)
            self.assertIn("set ATTITUDE_HOST_LIBRARY", p.stdout)

    def test_result_constants_are_the_librarys(self):
        for code, name in abi.RESULT_NAMES.items():
            with self.subTest(name=name):
                self.assertEqual(api().atth_result_name(code).decode(), name)


class Listing(unittest.TestCase):
    def setUp(self):
        self.host = attitude.Host()

    def tearDown(self):
        self.host.close()

    def test_the_same_filters_as_the_cli(self):
        rc, out = support.run_cli("plugins")
        self.assertEqual(rc, 0, out)
        ids = {f.id for f in self.host.filters}
        for fid in ("madgwick", "mahony", "gyro", "triad", "c_complementary", "vqf", "ekf"):
            self.assertIn(fid, ids)
        cli_ids = {line.split()[0] for line in out.splitlines()[2:] if line.strip() and not line.startswith(("warning", "-"))}
        self.assertTrue(ids <= cli_ids, "%s not listed by `attitude plugins`" % (ids - cli_ids))
        self.assertEqual(self.host.problems, [])
        for f in self.host.filters:
            self.assertTrue(os.path.isfile(f.file), f.file)

    def test_a_filter_and_its_parameters(self):
        # The values madgwick's descriptor declares (plugins/madgwick/madgwick.cpp).
        m = self.host.filter("madgwick")
        self.assertEqual(m.id, "madgwick")
        self.assertTrue(m.capabilities & abi.ATT_CAP_OUT_GYRO_BIAS)
        self.assertIn("gyro-bias", m.capability_names)
        beta = m.param("beta")
        self.assertEqual((beta.type, beta.unit, beta.min, beta.max, beta.default, beta.count), ("real", "rad/s", 0.0, 10.0, 0.08, 1))
        self.assertTrue(beta.runtime)
        self.assertFalse(m.param("zeta_start_s").runtime)
        scale = m.param("mag_reference_scale")
        self.assertEqual((scale.type, scale.labels, scale.default), ("enum", ("full", "half"), 0.0))
        with self.assertRaises(KeyError):
            m.param("betta")

    def test_unknown_filter_suggests_a_close_id(self):
        with self.assertRaises(attitude.NotFoundError) as c:
            self.host.filter("madgwik")
        self.assertIn("did you mean 'madgwick'", str(c.exception))
        with self.assertRaises(attitude.NotFoundError) as c:
            self.host.create("madgwik")
        self.assertIn("did you mean 'madgwick'", str(c.exception))
        self.assertEqual(c.exception.code, abi.ATTH_E_NOT_FOUND)
        self.assertEqual(c.exception.code_name, "ATTH_E_NOT_FOUND")
        self.assertIsInstance(c.exception, LookupError)

    def test_open_file_and_search_folders(self):
        with attitude.Host.open_file(os.path.join(support.PLUGIN_DIR, "mahony.so")) as h:
            self.assertEqual([f.id for f in h.filters], ["mahony"])
        with attitude.Host([support.TEST_PLUGIN_DIR]) as h:
            self.assertEqual(h.filter("sdk-probe").id, "test.sdk-probe")  # the part after the last '.'
            self.assertTrue(any("default_out_of_range.so" in p and "default 5" in p for p in h.problems))

    def test_rejected_file_is_a_load_error_with_the_loaders_message(self):
        with self.assertRaises(attitude.LoadError) as c:
            attitude.Host.open_file(support.test_plugin("default_out_of_range"))
        self.assertIn("default_out_of_range.so", str(c.exception))
        self.assertIn("default 5 outside [0, 1]", str(c.exception))
        self.assertEqual(c.exception.code, abi.ATTH_E_LOAD)


class Parameters(unittest.TestCase):
    def setUp(self):
        self.host = attitude.Host([support.TEST_PLUGIN_DIR])
        self.probe = self.host.create("test.sdk-probe")

    def tearDown(self):
        self.probe.close()
        self.host.close()

    def test_every_type_round_trips(self):
        p = self.probe
        self.assertEqual(p.params, {"gain": 0.5, "count": 3, "flag": False, "mode": "b", "offset": (0.0, 0.0, 0.0),
                                    "throw_at_s": 1e9, "fail_at_s": 1e9, "sleep_us": 0.0})
        p.set("gain", 0.25)
        p.set("count", 7)
        p.set("flag", True)
        p.set("mode", "c")
        p.set("offset", [0.1, 0.0, -0.2])
        self.assertEqual((p.get("gain"), p.get("count"), p.get("flag"), p.get("mode"), p.get("offset")),
                         (0.25, 7, True, "c", (0.1, 0.0, -0.2)))
        p.set("mode", 0)  # an enum's index
        p.set("flag", "false")  # text as a graph writes it
        p.set("offset", "[0.5, 0.25, 0]")
        self.assertEqual((p.get("mode"), p.get("flag"), p.get("offset")), ("a", False, (0.5, 0.25, 0.0)))

    def test_refused_values_raise_with_the_c_message(self):
        p = self.probe
        cases = [
            ("gain", 1.5, attitude.OutOfRangeError, "parameter 'gain'"),
            ("count", 2.5, attitude.OutOfRangeError, "parameter 'count'"),
            ("mode", "d", attitude.OutOfRangeError, "'d' is not one of: a, b, c"),
            ("offset", [0.0, 2.0, 0.0], attitude.OutOfRangeError, "parameter 'offset'"),
            ("offset", 0.1, attitude.InvalidArgumentError, "parameter 'offset'"),  # a vector set as a scalar
            ("gian", 0.1, attitude.NotFoundError, "gian"),
        ]
        for key, value, exc, text in cases:
            with self.subTest(key=key, value=value):
                with self.assertRaises(exc) as c:
                    p.set(key, value)
                self.assertIn(text, str(c.exception))
                self.assertEqual(str(c.exception), api().atth_last_error().decode())
        self.assertEqual(p.get("gain"), 0.5)  # nothing changed
        self.assertIsInstance(c.exception, LookupError)

    def test_construction_time_parameters_after_initialize(self):
        p = self.probe
        p.initialize()
        p.set("gain", 0.75)  # runtime
        with self.assertRaises(attitude.BadStateError) as c:
            p.set("count", 4)
        self.assertIn("count", str(c.exception))
        self.assertEqual(p.get("count"), 3)


class Running(unittest.TestCase):
    def setUp(self):
        self.host = attitude.Host()

    def tearDown(self):
        self.host.close()

    def test_gyro_integration_of_a_constant_rate_is_exact(self):
        # The gyro plugin integrates q_k = q_{k-1} (x) exp(w dt / 2) exactly; for w = (0, 0, 0.5) rad/s from
        # the identity, q(t) = (cos(w t / 2), 0, 0, sin(w t / 2)). 200 steps: rounding ~ 200 eps.
        g = self.host.create("gyro")
        g.initialize(q0=(1, 0, 0, 0), t_ns=0)
        t_ns, gyro = constant_rate(200, 100.0, (0.0, 0.0, 0.5))
        t_ns = t_ns + 10_000_000  # the first sample one step after the initial attitude
        res = g.update_batch(t_ns=t_ns, gyro=gyro)
        ang = 0.5 * t_ns * 1e-9
        want = np.column_stack([np.cos(ang / 2), 0 * ang, 0 * ang, np.sin(ang / 2)])
        np.testing.assert_allclose(res.q, want, rtol=0, atol=1e-13)
        self.assertEqual(g.attitude, tuple(res.q[-1]))

    def test_single_samples_equal_the_batch_bitwise(self):
        t_ns, _, gyro, accel, mag = support.synthetic_recording(100.0, 8.0, seed=5)
        a = self.host.create("madgwick")
        b = self.host.create("madgwick")
        a.initialize()
        b.initialize()
        batch = a.update_batch(t_ns=t_ns, gyro=gyro, accel=accel, mag=mag)
        for i in range(len(t_ns)):
            out = b.update(t_ns=int(t_ns[i]), gyro=gyro[i], accel=accel[i], mag=mag[i])
            self.assertEqual(out.t_ns, int(t_ns[i]))
            self.assertEqual(out.q, tuple(batch.q[i]))
            self.assertEqual(out.status, int(batch.status[i]))
        # Per-sample bias (the slower path) gives the same attitudes and statuses, and the bias of the last
        # sample is the filter's.
        c = self.host.create("madgwick")
        c.initialize()
        slow = c.update_batch(t_ns=t_ns, gyro=gyro, accel=accel, mag=mag, gyro_bias=True)
        self.assertTrue(np.array_equal(slow.q, batch.q))
        self.assertTrue(np.array_equal(slow.status, batch.status))
        self.assertEqual(tuple(slow.gyro_bias[-1]), c.gyro_bias)
        self.assertEqual(tuple(slow.gyro_bias[-1]), b.gyro_bias)
        self.assertIsNone(batch.gyro_bias)

    def test_seconds_and_nanoseconds_agree(self):
        # t = i / 100 s converts to the nearest ns, i * 10^7: the same samples.
        n = 300
        t_ns, _, gyro, accel, mag = support.synthetic_recording(100.0, (n - 1) / 100.0, seed=9)
        a = self.host.create("mahony")
        b = self.host.create("mahony")
        a.initialize()
        b.initialize()
        qa = a.update_batch(t_ns=t_ns, gyro=gyro, accel=accel, mag=mag).q
        qb = b.update_batch(np.arange(n) / 100.0, gyro, accel, mag).q
        self.assertTrue(np.array_equal(qa, qb))

    def test_flags_select_the_sensors(self):
        # Only the gyro flagged: madgwick skips both corrections.
        f = self.host.create("madgwick")
        f.initialize(q0=(1, 0, 0, 0))
        out = f.update(t=0.01, gyro=(0, 0, 0), accel=(0, 0, 9.81), mag=(0, 20, -40), flags=abi.ATT_S_GYRO)
        self.assertEqual(out.status & (abi.ATT_ST_ACCEL_SKIPPED | abi.ATT_ST_MAG_SKIPPED),
                         abi.ATT_ST_ACCEL_SKIPPED | abi.ATT_ST_MAG_SKIPPED)
        out = f.update(t=0.02, gyro=(0, 0, 0), accel=(0, 0, 9.81), mag=(0, 20, -40))
        self.assertEqual(out.status & (abi.ATT_ST_ACCEL_SKIPPED | abi.ATT_ST_MAG_SKIPPED), 0)
        # No attitude yet: None, not an exception; a covariance the filter does not output: None.
        g = self.host.create("madgwick")
        g.initialize()
        out = g.update(t=0.0, gyro=(0, 0, 0))
        self.assertIsNone(out.q)
        self.assertTrue(out.status & abi.ATT_ST_UNINITIALIZED)
        self.assertIsNone(g.covariance)
        e = self.host.create("ekf")
        e.initialize()
        e.update(t=0.0, gyro=(0, 0, 0), accel=(0, 0, 9.81), mag=(0, 20, -40))
        cov = e.covariance
        self.assertEqual(len(cov), 9)
        self.assertTrue(all(math.isfinite(x) for x in cov))

    def test_ned_frame(self):
        # Device level, field north and down: the attitude is the identity in ENU, and in NED the half turn
        # about (1, 1, 0) / sqrt(2) that maps ENU to NED: (0, 1/sqrt(2), 1/sqrt(2), 0) up to sign.
        for frame, want in (("enu", (1.0, 0.0, 0.0, 0.0)), ("ned", (0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0))):
            f = self.host.create("triad", frame=frame)
            f.initialize()
            q = f.update(t=0.0, accel=(0, 0, 9.81), mag=(0, 20, -40)).q
            s = 1.0 if sum(a * b for a, b in zip(q, want)) >= 0 else -1.0
            for a, b in zip(q, want):
                self.assertAlmostEqual(s * a, b, delta=1e-12)
        with self.assertRaises(attitude.UnsupportedError):
            self.host.create("c_complementary", frame="ned")
        with self.assertRaises(ValueError):
            self.host.create("triad", frame="nwu")


class Errors(unittest.TestCase):
    def setUp(self):
        self.host = attitude.Host([support.TEST_PLUGIN_DIR])
        self.f = self.host.create("madgwick")

    def tearDown(self):
        self.f.close()
        self.host.close()

    def test_update_before_initialize(self):
        with self.assertRaises(attitude.BadStateError) as c:
            self.f.update(t=0.0, gyro=(0, 0, 0))
        self.assertEqual(c.exception.code_name, "ATT_E_BAD_STATE")
        with self.assertRaises(attitude.BadStateError):
            self.f.update_batch(np.array([0.0]), np.zeros((1, 3)))

    def test_time_must_increase(self):
        self.f.initialize()
        self.f.update(t=1.0, gyro=(0, 0, 0))
        with self.assertRaises(attitude.TimeOrderError) as c:
            self.f.update(t=1.0, gyro=(0, 0, 0))
        self.assertIn("ATT_E_TIME", str(c.exception))
        t = np.array([2.0, 3.0, 3.0, 4.0])
        with self.assertRaises(attitude.TimeOrderError) as c:
            self.f.update_batch(t, np.zeros((4, 3)))
        self.assertEqual(c.exception.processed, 2)

    def test_bad_initial_attitude(self):
        with self.assertRaises(attitude.InvalidArgumentError) as c:
            self.f.initialize(q0=(2, 0, 0, 0))
        self.assertIn("unit quaternion", str(c.exception))

    def test_a_plugin_failure_stops_the_batch_at_its_sample(self):
        # sdk_probe throws sdk::Error(ATT_E_NUMERIC) at the first sample with t >= fail_at_s: at 100 Hz with
        # fail_at_s = 0.045 s that is sample 5 (t = 0.05 s); samples 0..4 were processed.
        p = self.host.create("test.sdk-probe", params={"fail_at_s": 0.045})
        p.initialize()
        t_ns, gyro = constant_rate(100, 100.0, (0.1, 0.0, 0.0))
        with self.assertRaises(attitude.NumericError) as c:
            p.update_batch(t_ns=t_ns, gyro=gyro)
        self.assertEqual(c.exception.processed, 5)
        self.assertIn("failed on purpose", str(c.exception))
        p.close()

    def test_wrong_shapes_are_value_errors_before_any_call(self):
        self.f.initialize()
        with self.assertRaises(ValueError):
            self.f.update_batch(np.zeros(4), np.zeros((4, 2)))
        with self.assertRaises(ValueError):
            self.f.update_batch(np.zeros((4, 1)), np.zeros((4, 3)))
        with self.assertRaises(ValueError):
            self.f.update(t=0.0, gyro=(0, 0))
        with self.assertRaises(ValueError):
            self.f.update(gyro=(0, 0, 0))  # no time
        self.assertIsNone(self.f.status)  # nothing reached the filter

    def test_closed_handles(self):
        self.f.close()
        with self.assertRaises(attitude.AttitudeError):
            self.f.initialize()
        self.host.close()
        with self.assertRaises(attitude.AttitudeError):
            self.host.filters


if __name__ == "__main__":
    unittest.main()
