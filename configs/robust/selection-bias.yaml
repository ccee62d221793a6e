# robust's gyro-bias learning in motion (bias_max_rate, and tilt_bias_max_rate for the tilt update), its initial
# attitude uncertainty (init_attitude_sigma) and the heading clip around them (mag_clip) on the 84 recordings of
# the smartphone development set (100 Hz, own calibration: the benchmark's input), each user scored with the set
# chosen on the other user (docs/graph.md, "Cross-validated selection"); MichelObsF, the authors' technique, is
# the bar. plugins/robust/README.md ("Gyro bias learnt in motion") cites the tables.
#
#   attitude run configs/robust/selection-bias.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-bias
description: robust's bias learning in motion, initial attitude uncertainty and heading clip, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      bias_max_rate: [0.2, 2, 3, 5]
      tilt_bias_max_rate: [0, 0.5, 1, 1.5]
      init_attitude_sigma: [0.1, 0.3]
      mag_clip: [0.4, 0.7]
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
