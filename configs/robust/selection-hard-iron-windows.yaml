# robust's hard-iron estimator's windows (hard_iron_window, hard_iron_min_rate, hard_iron_norm_tol) on the 84
# recordings of the smartphone development set (100 Hz, own calibration: the benchmark's input), each user scored
# with the set chosen on the other user (docs/graph.md, "Cross-validated selection"); MichelObsF, the authors'
# technique, is the bar. plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-hard-iron-windows.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-hard-iron-windows
description: robust's hard-iron estimator's windows, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      hard_iron_window: [0.02, 0.04, 0.1]
      hard_iron_min_rate: [0.15, 0.3, 0.6]
      hard_iron_norm_tol: [3, 5, 10]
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
