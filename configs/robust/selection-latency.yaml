# robust's magnetometer latency estimator (mag_delay_offset, mag_delay_memory) and the clean field's bias learning
# (mag_clean_norm_tol, 0 = off) on the 84 recordings of the smartphone development set (100 Hz, own calibration: the
# benchmark's input), each user scored with the set chosen on the other user (docs/graph.md, "Cross-validated
# selection"); MichelObsF, the authors' technique, is the bar. plugins/robust/README.md ("Hard iron learnt online")
# cites the tables.
#
#   attitude run configs/robust/selection-latency.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-latency
description: robust's magnetometer latency estimator and the clean field's bias learning, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      mag_delay_offset: [-0.02, -0.012, -0.005]
      mag_delay_memory: [10, 30, 100]
      mag_clean_norm_tol: [0, 2, 4]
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
