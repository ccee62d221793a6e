"""The binding runs the same plugins as the `attitude` program: on a BROAD-like trial generated with numpy
(written as BROAD's CSV copy, which `attitude run` reads), each filter's attitudes through Python equal the
CLI's estimates sink to 1e-9.

The bound: both sides run the same plugin code on the same doubles (the CSV holds 17 significant digits,
which the reader parses back exactly; t_ns is computed as the reader does), so they agree bitwise except
for the sink's text, which has 12 significant digits: |error| <= 0.5e-12 per component of a unit
quaternion. 1e-9 leaves room for nothing else."""

import csv
import os
import tempfile
import unittest

import numpy as np

import attitude
import support

RATE = 286.0  # Hz, BROAD's sampling rate order
FILTERS = [
    ("madgwick", "madgwick", {}),
    ("madgwick_broad", "madgwick", {"beta": 0.12, "zeta": 0.0}),  # BROAD's trial-agnostic parameters
    ("madgwick_half_nwu", "madgwick", {"mag_reference_scale": "half", "gradient_frame": "nwu"}),
    ("mahony", "mahony", {}),
    ("vqf", "vqf", {}),
    ("ekf", "ekf", {}),
    ("gyro", "gyro", {}),
]


def yaml_value(v):
    return v if isinstance(v, str) else repr(float(v))


class AgainstCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="attitude-python-")
        d = cls.tmp.name
        cls.t_ns, cls.truth, cls.gyro, cls.accel, cls.mag = support.synthetic_recording(RATE, 30.0)
        csv_path = os.path.join(d, "synthetic_trial.csv")
        support.write_broad_csv(csv_path, RATE, cls.t_ns, cls.truth, cls.gyro, cls.accel, cls.mag)
        lines = ["experiment: python-binding", "inputs:", "  - {type: broad, paths: [\"%s\"]}" % csv_path, "filters:"]
        for name, plugin, params in FILTERS:
            p = ", ".join("%s: %s" % (k, yaml_value(v)) for k, v in params.items())
            lines.append("  - {plugin: %s, name: %s, params: {%s}}" % (plugin, name, p))
        lines += ["sinks:", "  - {type: estimates, dir: estimates}", ""]
        graph = os.path.join(d, "graph.yaml")
        with open(graph, "w") as f:
            f.write("\n".join(lines))
        cls.out = os.path.join(d, "out")
        cls.rc, cls.log = support.run_cli("run", graph, "-o", cls.out, "-q")
        cls.host = attitude.Host()

    @classmethod
    def tearDownClass(cls):
        cls.host.close()
        cls.tmp.cleanup()

    def cli_estimates(self, name):
        path = os.path.join(self.out, "estimates", "synthetic_trial", name + ".csv")
        with open(path) as f:
            rows = list(csv.reader(f))
        self.assertEqual(rows[0], ["t", "qw", "qx", "qy", "qz"])
        return np.array([[float(x) for x in r] for r in rows[1:]])

    def test_the_cli_ran(self):
        self.assertEqual(self.rc, 0, self.log)

    def test_every_filter_matches_the_cli(self):
        self.assertEqual(self.rc, 0, self.log)
        n = len(self.t_ns)
        for name, plugin, params in FILTERS:
            with self.subTest(filter=name):
                ref = self.cli_estimates(name)
                self.assertEqual(ref.shape, (n, 5))
                # The sink's time column is t_ns * 1e-9 with 9 decimals: the same clock.
                np.testing.assert_allclose(ref[:, 0], self.t_ns * 1e-9, rtol=0, atol=1e-9)
                f = self.host.create(plugin, rate_hz=RATE, params=params)  # the runner passes the rate too
                f.initialize()
                res = f.update_batch(t_ns=self.t_ns, gyro=self.gyro, accel=self.accel, mag=self.mag)
                self.assertEqual(res.q.shape, (n, 4))
                self.assertTrue(np.array_equal(np.isnan(res.q), np.isnan(ref[:, 1:])), "NaN rows differ")
                has = ~np.isnan(res.q[:, 0])
                self.assertGreater(int(has.sum()), n - 10)  # an attitude from (almost) the first sample
                err = np.max(np.abs(res.q[has] - ref[has, 1:]))
                self.assertLessEqual(err, 1e-9, "%s: max |q_python - q_cli| = %g" % (name, err))
                f.close()


if __name__ == "__main__":
    unittest.main()
