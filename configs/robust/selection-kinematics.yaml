# robust's field-kinematics windows: the latency estimator's (mag_delay_window, mag_delay_min_rate) and the hard-
# iron estimator's rate limit (hard_iron_max_rate) on the 84 recordings of the smartphone development set (100 Hz,
# own calibration: the benchmark's input), each user scored with the set chosen on the other user (docs/graph.md,
# "Cross-validated selection"); MichelObsF, the authors' technique, is the bar. plugins/robust/README.md ("Hard iron
# learnt online") cites the tables.
#
#   attitude run configs/robust/selection-kinematics.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-kinematics
description: robust's field-kinematics windows, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      mag_delay_window: [0.03, 0.05, 0.1]
      mag_delay_min_rate: [0.25, 0.5, 1]
      hard_iron_max_rate: [2, 3, 5]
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
