# robust's online hard-iron estimate (hard_iron_prior: the weight of its zero prior, 0 = off) and the speed
# weighting of its windows (hard_iron_speed, hard_iron_speed_tau; speed 0 = every window at full weight) on the
# 84 recordings of the smartphone development set (100 Hz, own calibration: the benchmark's input), each user
# scored with the set chosen on the other user (docs/graph.md, "Cross-validated selection"); MichelObsF, the
# authors' technique, is the bar. plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-hard-iron.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-hard-iron
description: robust's online hard-iron estimate and the speed weighting of its windows, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params:
      hard_iron_prior: [0, 2, 5, 10]
      hard_iron_speed: [0, 0.1, 0.2, 0.4]
      hard_iron_speed_tau: [0.5, 1]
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
