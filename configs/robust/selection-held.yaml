# How robust's held-reading parameters were chosen (held_after, held_gyro_noise): swept on the 84 recordings of
# the smartphone development set (100 Hz, own calibration: the benchmark's input, whose "gaps: hold" repeats a
# sensor's last reading across a gap), each user scored with the set chosen on the other user (docs/graph.md,
# "Cross-validated selection"). held_after 0 is the filter without the feature. BROAD has no held readings:
# selection-held-broad.yaml shows its scores do not depend on these parameters. plugins/robust/README.md cites
# the tables.
#
#   attitude run configs/robust/selection-held.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-held
description: robust's held-reading parameters, chosen in sample and cross-validated by user.
filters:
  - plugin: robust
    params: {held_after: [0, 0.1, 0.2], held_gyro_noise: [0.5, 2, 5]}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
