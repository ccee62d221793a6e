# robust-smoother's parameters on the phones, chosen in sample and cross-validated by user (choose on one
# user, score on the other, both ways; docs/graph.md, "Cross-validated selection"), against robust.
#
#   attitude run configs/robust/smoother-selection.yaml
#
# The smoother is non-causal: its rows, selection and sweep are the table-offline* files, apart from the
# causal filters' (plugins/smoother/README.md has the measured tables).
base: ../tyrex/benchmark.yaml
experiment: smoother-selection
description: robust-smoother's output lead, backward re-timing and reference prior, chosen in sample and cross-validated by user.
filters:
  - plugin: robust
  - plugin: robust-smoother
    params: {gyro_delay: [0.004, 0.0075, 0.015], smooth_mag_offset: [0.0, 0.012, 0.024], smooth_ref_prior: [false, true]}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
