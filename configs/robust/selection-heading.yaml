# robust's heading and rest parameters (mag_noise, mag_ref_tau, gyro_bias_rw, zaru_noise; 0 = no zero-rate update)
# on the 84 recordings of the smartphone development set (100 Hz, own calibration: the benchmark's input), each user
# scored with the set chosen on the other user (docs/graph.md, "Cross-validated selection"); MichelObsF, the
# authors' technique, is the bar. plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-heading.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-heading
description: robust's heading and rest parameters, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      mag_noise: [14, 20, 28]
      mag_ref_tau: [10, 20, 40]
      gyro_bias_rw: [2e-7, 2e-6, 2e-5]
      zaru_noise: [0, 0.005, 0.02]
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
