# SPDX-License-Identifier: MIT
"""Notebook-style walk through the Python package: read a BROAD trial, run filters on it, score them with the
program's metrics, then run a whole graph. Run from the repository:

    python3 python/examples/score_broad.py [TRIAL.mat]

(the trial shipped in datasets/broad/ by default).
"""

import os
import sys
import tempfile

import numpy as np

import attitude

HERE = os.path.dirname(os.path.abspath(__file__))
trial = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "datasets", "broad",
                                                             "01_undisturbed_slow_rotation_A.mat")

# %% The recording, as a graph input reads it.
rec = attitude.read_broad(trial)
print(rec)
print("scored samples: %d of %d; data: %s (%s)" % (rec.scored.sum(), len(rec), rec.info["dataset"], rec.info["license"]))
print("cite:", rec.info["citation"])

# %% Filters, each run over the recording as a graph job does, then scored.
with attitude.Host() as host:
    rows = []
    for plugin, params in [("gyro", {}), ("madgwick", {"beta": 0.05}), ("mahony", {}), ("vqf", {})]:
        if plugin not in [f.id for f in host.filters]:
            continue
        f = host.create(plugin, rate_hz=rec.rate_hz, params=params)
        q = rec.estimate(f)
        f.close()
        s = rec.score(q)
        rows.append((plugin, s["total_rmse"], s["heading_rmse"], s["inclination_rmse"], s["n"]))
print("\n%-10s %8s %8s %12s %8s" % ("filter", "total", "heading", "inclination", "n"))
for r in rows:
    print("%-10s %8.3f %8.3f %12.3f %8d" % r)

# %% The error over time of one filter, computed here from the arrays (BROAD's total error, degrees).
with attitude.Host() as host:
    q = rec.estimate(host.create("madgwick", rate_hz=rec.rate_hz, params={"beta": 0.05}))
w = np.abs(np.sum(q * rec.truth, axis=1))  # |<q_est, q_true>| = cos(angle / 2)
angle = np.degrees(2 * np.arccos(np.clip(w, 0, 1)))
print("\nmadgwick: median error %.2f deg, 95th percentile %.2f deg over the scored samples"
      % (np.nanmedian(angle[rec.scored]), np.nanpercentile(angle[rec.scored], 95)))

# %% A whole graph, through the program's runner (tables and run.json, nothing printed).
with tempfile.TemporaryDirectory() as d:
    graph = os.path.join(d, "g.yaml")
    with open(graph, "w") as fh:
        fh.write("experiment: example\ninputs: [{type: broad, paths: [\"%s\"]}]\n"
                 "filters: [{plugin: madgwick, params: {beta: [0.02, 0.05, 0.1]}}]\n"
                 "sinks: [{type: metrics, metrics: [total_rmse], out: scores}]\n" % os.path.abspath(trial))
    result = attitude.run_graph(graph, os.path.join(d, "out"))
    print("\nrun ok: %s; tables: %s" % (result.ok, sorted(result.tables)))
    for row in result.tables["scores-sweep"]["rows"]:
        print("  ", row)
    print("madgwick as run:", result.run["filters"][0]["param_sets"][0])
