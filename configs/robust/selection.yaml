# How robust's magnetometer gate was chosen: its three gate parameters swept around the defaults on the 84
# recordings of the smartphone development set (100 Hz, own calibration: the benchmark's input), each user
# scored with the set chosen on the other user (docs/graph.md, "Cross-validated selection"). MichelObsF,
# the authors' technique, is the bar (one set: its out-of-fold score is its in-sample one).
# plugins/robust/README.md cites the tables.
#
#   attitude run configs/robust/selection.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection
description: robust's gate parameters, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params: {mag_norm_tol: [10, 12, 15, 20], mag_clear_time: [2, 3, 4], mag_new_time: [0, 5]}
  - plugin: fourati
    name: MichelObsF
    params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}
    gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: before, replay_params: {beta: 2}}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
