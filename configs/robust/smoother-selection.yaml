# robust-smoother's parameters on the phones, chosen in sample and cross-validated by user (choose on one
# user, score on the other, both ways; docs/graph.md, "Cross-validated selection"), against robust.
#
#   attitude run configs/robust/smoother-selection.yaml
#
# The smoother is non-causal: its rows, selection and sweep are the table-offline* files, apart from the
# causal filters' (plugins/smoother/README.md has the measured tables).
base: ../tyrex/benchmark.yaml
experiment: smoother-selection
description: robust-smoother's passes' heading clip, accelerometer noise and norm gate, chosen in sample and cross-validated by user.
filters:
  - plugin: robust
  - plugin: robust-smoother
    params: {mag_clip: [0.25, 0.35], acc_noise: [2, 3], mag_norm_tol: [10, 15]}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
