# robust's heading random walk while the field is not used (mag_reject_noise, issue 13 part 4: heading weights
# that follow the evidence) on the 84 recordings of the smartphone development set (100 Hz, own calibration:
# the benchmark's input), each user scored with the value chosen on the other user (docs/graph.md,
# "Cross-validated selection"); MichelObsF, the authors' technique, is the bar. plugins/robust/README.md
# ("Heading random walk while the field is rejected") cites the tables.
#
#   attitude run configs/robust/selection-reject.yaml
base: ../tyrex/benchmark.yaml
experiment: robust-selection-reject
description: robust's heading random walk while the field is rejected, chosen in sample and cross-validated by user, against MichelObsF.
filters:
  - plugin: robust
    params: {mag_reject_noise: [0, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05, 0.07]}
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
