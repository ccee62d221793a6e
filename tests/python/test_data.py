"""The package beyond filters: its version and type marker, explicit time units, recordings read through the
C host API (BROAD, the smartphone benchmark), scoring with the program's metrics, and whole graph runs; each
checked against the `attitude` program on the same data, or against values that follow from the math."""

import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import attitude

import support

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BROAD_TRIAL = os.path.join(REPO, "datasets", "broad", "01_undisturbed_slow_rotation_A.mat")
DATASETS = os.environ.get("ATTITUDE_DATASETS", os.path.join(os.path.dirname(REPO), "shared", "datasets"))
TYREX_ROOT = os.path.join(os.environ.get("ATTITUDE_CACHE", os.path.expanduser("~/.cache/attitude")), "tyrex-dev",
                          "tyrex")
TYREX_RECORDING = "Guillaume_Nexus5_Dist_AR"


def cli_run(graph_text, folder):
    """Runs a graph with the program; returns run.json as a dict."""
    path = os.path.join(folder, "graph.yaml")
    with open(path, "w") as fh:
        fh.write(graph_text)
    out = os.path.join(folder, "cli")
    rc, log = support.run_cli("run", path, "-o", out, "-q", "-p", support.PLUGIN_DIR)
    if rc != 0:
        raise AssertionError("attitude run failed (%d): %s" % (rc, log))
    with open(os.path.join(out, "run.json")) as fh:
        return json.load(fh)


def rz(deg):
    a = math.radians(deg) / 2
    return np.array([math.cos(a), 0.0, 0.0, math.sin(a)])


class Package(unittest.TestCase):
    def test_version_is_the_project_version(self):
        self.assertEqual(attitude.__version__, support.PROJECT_VERSION)
        self.assertEqual(attitude.__version__, attitude.version())

    def test_typed_marker(self):
        self.assertTrue(os.path.isfile(os.path.join(os.path.dirname(attitude.__file__), "py.typed")))

    def test_python_m_attitude_runs_the_program(self):
        env = dict(os.environ, PATH=os.path.dirname(os.path.abspath(support.CLI)) + os.pathsep + os.environ["PATH"])
        p = subprocess.run([os.sys.executable, "-m", "attitude", "describe", "madgwick", "-p", support.PLUGIN_DIR],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, env=env)
        self.assertEqual(p.returncode, 0, p.stdout)
        self.assertIn("beta", p.stdout)


class TimeUnits(unittest.TestCase):
    def setUp(self):
        self.host = attitude.Host()
        self.n = 10
        self.gyro = np.tile([0.0, 0.0, 0.5], (self.n, 1))

    def tearDown(self):
        self.host.close()

    def fresh(self):
        g = self.host.create("gyro")
        g.initialize(q0=(1, 0, 0, 0), t=0.0)
        return g

    def test_an_integer_array_as_seconds_is_an_error(self):
        with self.assertRaises(TypeError) as c:
            self.fresh().update_batch(np.arange(1, self.n + 1), self.gyro)
        self.assertIn("t_ns", str(c.exception))

    def test_float_seconds_integer_ns_by_name_and_explicit_units_agree(self):
        # gyro integration of 0.5 rad/s about z for 1..10 s from the identity: yaw(t) = 0.5 t exactly.
        t = np.arange(1, self.n + 1, dtype=float)
        want = np.column_stack([np.cos(0.25 * t), 0 * t, 0 * t, np.sin(0.25 * t)])
        a = self.fresh().update_batch(t, self.gyro).q
        b = self.fresh().update_batch(t_ns=np.arange(1, self.n + 1, dtype=np.int64) * 1_000_000_000, gyro=self.gyro).q
        c = self.fresh().update_batch(np.arange(1, self.n + 1), self.gyro, time_unit="s").q
        np.testing.assert_allclose(a, want, rtol=0, atol=1e-12)
        self.assertTrue(np.array_equal(a, b))
        self.assertTrue(np.array_equal(a, c))

    def test_ambiguous_or_contradictory_times_are_errors(self):
        f = self.fresh()
        with self.assertRaises(TypeError):
            f.update_batch(np.arange(3.0), self.gyro[:3], t_ns=np.arange(3))
        with self.assertRaises(TypeError):
            f.update_batch(gyro=self.gyro[:3])
        with self.assertRaises(TypeError):
            f.update_batch(t_ns=np.arange(3.0), gyro=self.gyro[:3])  # floats are not nanoseconds
        with self.assertRaises(ValueError):
            f.update_batch(t_ns=np.arange(3), gyro=self.gyro[:3], time_unit="s")


class Broad(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.rec = attitude.read_broad(BROAD_TRIAL)

    def test_the_trial_as_read(self):
        r = self.rec
        self.assertEqual(r.name, "01_undisturbed_slow_rotation_A")
        self.assertEqual(r.info["dataset"], "BROAD")
        self.assertEqual(r.info["license"], "CC-BY-4.0")
        self.assertIn("Laidig", r.info["citation"])
        n = len(r)
        self.assertEqual(r.gyro.shape, (n, 3))
        self.assertEqual(r.truth.shape, (n, 4))
        self.assertTrue(np.all(np.diff(r.t_ns) > 0))
        # The trial's clock: sample i at round(i * 1e9 / rate) ns (285.714 Hz, a 3.5 ms step).
        self.assertAlmostEqual(r.rate_hz, 1e3 / 3.5, places=9)
        np.testing.assert_array_equal(r.t_ns, np.round(np.arange(n) * 1e9 / r.rate_hz).astype(np.int64))
        ok = np.all(np.isfinite(r.truth), axis=1)
        np.testing.assert_allclose(np.linalg.norm(r.truth[ok], axis=1), 1.0, rtol=0, atol=1e-12)
        self.assertTrue(np.array_equal(r.output_rotation, [1.0, 0.0, 0.0, 0.0]))
        self.assertIsNone(r.mag_ref)
        self.assertGreater(int(r.scored.sum()), 0)
        self.assertLess(int(r.scored.sum()), n)  # the rest phases are not scored

    def test_the_truth_scores_zero_and_a_yaw_offset_scores_as_heading(self):
        r = self.rec
        ok = np.all(np.isfinite(r.truth), axis=1)
        n_scored = int((ok & r.scored).sum())
        s = r.score(r.truth)
        self.assertEqual(s["n"], n_scored)
        self.assertLess(s["total_rmse"], 2e-6)  # the same acos conditioning as below
        # q_est = Rz(10 deg) (x) q_true: the earth-frame error is a 10 deg rotation about the vertical, all of
        # it heading, none inclination, whatever the attitude.
        est = support.quat_mul(rz(10.0), r.truth)
        s = r.score(est)
        self.assertAlmostEqual(s["total_rmse"], 10.0, delta=1e-9)
        self.assertAlmostEqual(s["heading_rmse"], 10.0, delta=1e-9)
        # Inclination 2 acos(sqrt(w^2 + z^2)) of an error with w^2 + z^2 = 1 - eps: acos near 1 turns a rounding
        # eps ~ 1e-16 into sqrt(2 eps) ~ 1.5e-8 rad, i.e. up to ~2e-6 deg.
        self.assertLess(s["inclination_rmse"], 2e-6)
        # With the mean error removed, the constant offset is gone.
        self.assertLess(r.score(est, remove_offset=True)["total_rmse"], 2e-6)
        # Nothing to score: every value NaN, n = 0.
        s = r.score(np.full((len(r), 4), np.nan))
        self.assertEqual(s["n"], 0)
        self.assertTrue(all(math.isnan(s[m]) for m in attitude.metric_ids()))
        with self.assertRaises(ValueError):
            r.score(r.truth[:10])

    def test_python_scores_equal_the_program_and_run_graph(self):
        graph = ("experiment: py-broad\ninputs: [{type: broad, paths: [\"%s\"]}]\n"
                 "filters: [{plugin: madgwick, params: {beta: 0.05}}, mahony]\n"
                 "sinks: [{type: metrics, metrics: [total_rmse, heading_rmse, inclination_rmse], out: scores}]\n"
                 % BROAD_TRIAL)
        with tempfile.TemporaryDirectory() as d:
            ref = cli_run(graph, d)
            with attitude.Host() as host:
                for job, (plugin, params) in zip(ref["jobs"], [("madgwick", {"beta": 0.05}), ("mahony", {})]):
                    f = host.create(plugin, rate_hz=self.rec.rate_hz, params=params)
                    s = self.rec.score(self.rec.estimate(f))
                    f.close()
                    self.assertEqual(s["n"], job["scores"]["n"])
                    for m in ("total_rmse", "heading_rmse", "inclination_rmse", "qad_mean"):
                        self.assertAlmostEqual(s[m], job["scores"][m], delta=1e-12, msg="%s %s" % (plugin, m))
            # The same graph through the C API's runner: the same run.json scores and the table files.
            res = attitude.run_graph(os.path.join(d, "graph.yaml"), os.path.join(d, "api"))
            self.assertTrue(res.ok, res.problems)
            self.assertEqual([j["scores"] for j in res.run["jobs"]], [j["scores"] for j in ref["jobs"]])
            self.assertEqual(res.tables["scores"]["columns"][:3], ["filter", "recording", "total"])
            self.assertEqual(len(res.tables["scores"]["rows"]), 2)
            # run.json says what ran: every parameter of madgwick, beta as given, the others defaulted.
            mw = res.run["filters"][0]
            self.assertEqual(mw["plugin"], "madgwick")
            self.assertTrue(os.path.isabs(mw["file"]))
            zeta_default = attitude.Host().filter("madgwick").param("zeta").default
            self.assertEqual(mw["param_sets"][0]["beta"], "0.05")
            self.assertEqual(float(mw["param_sets"][0]["zeta"]), zeta_default)
            self.assertEqual(res.run["attitude_version"], attitude.__version__)

    def test_run_graph_refuses_an_unwritable_folder_before_running(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "g.yaml")
            with open(path, "w") as fh:
                fh.write("experiment: x\ninputs: [{type: broad, paths: [\"%s\"]}]\nfilters: [gyro]\n"
                         "sinks: [{type: metrics, metrics: [total_rmse]}]\n" % BROAD_TRIAL)
            with self.assertRaises(attitude.InvalidArgumentError) as c:
                attitude.run_graph(path, "/proc/attitude-nope")
            self.assertIn("/proc/attitude-nope", str(c.exception))

    def test_a_missing_trial_is_not_found(self):
        with self.assertRaises(attitude.NotFoundError):
            attitude.read_broad("/nonexistent/trial.mat")


@unittest.skipUnless(os.path.isfile(os.path.join(TYREX_ROOT, "manifest.csv")) and os.path.isdir(os.path.join(DATASETS, "wmm")),
                     "the smartphone development set (tools/dev-datasets.sh) or the WMM files are not here")
class Tyrex(unittest.TestCase):
    def test_a_smartphone_recording_scores_as_the_program(self):
        rec = attitude.read_tyrex(TYREX_ROOT, os.path.join(DATASETS, "wmm"), TYREX_RECORDING)
        self.assertEqual(rec.name, TYREX_RECORDING)
        self.assertEqual(rec.info["license"], "CeCILL-2.1")
        self.assertAlmostEqual(rec.rate_hz, 100.0)
        self.assertIsNotNone(rec.mag_ref)
        self.assertGreater(rec.gravity, 9.7)
        graph = ("experiment: py-tyrex\ninputs: [{type: tyrex, root: \"%s\", wmm: \"%s\", recordings: [%s]}]\n"
                 "filters: [madgwick]\nsinks: [{type: metrics, metrics: [qad_mean, yaw_mean]}]\n"
                 % (TYREX_ROOT, os.path.join(DATASETS, "wmm"), TYREX_RECORDING))
        with tempfile.TemporaryDirectory() as d:
            job = cli_run(graph, d)["jobs"][0]
        with attitude.Host() as host:
            f = host.create("madgwick", rate_hz=rec.rate_hz)
            s = rec.score(rec.estimate(f))
        self.assertEqual(s["n"], job["scores"]["n"])
        self.assertAlmostEqual(s["qad_mean"], job["scores"]["qad_mean"], delta=1e-12)
        self.assertAlmostEqual(s["yaw_mean"], job["scores"]["yaw_mean"], delta=1e-12)

    def test_an_unknown_recording_is_not_found(self):
        with self.assertRaises(attitude.NotFoundError) as c:
            attitude.read_tyrex(TYREX_ROOT, os.path.join(DATASETS, "wmm"), "nobody_nophone")
        self.assertIn("nobody_nophone", str(c.exception))


if __name__ == "__main__":
    unittest.main()
