# robust's gyro-bias learning in motion (bias_max_rate, and tilt_bias_max_rate for the tilt update), its initial
# attitude uncertainty (init_attitude_sigma) and the heading clip around them (mag_clip) on BROAD's 13 trials,
# chosen in sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial
# out, against VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Gyro bias learnt
# in motion") cites the tables.
#
#   attitude run configs/robust/selection-bias-broad.yaml
experiment: robust-selection-bias-broad
description: robust's bias learning in motion, initial attitude uncertainty and heading clip, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params:
      bias_max_rate: [0.2, 2, 3, 5]
      tilt_bias_max_rate: [0, 0.5, 1, 1.5]
      init_attitude_sigma: [0.1, 0.3]
      mag_clip: [0.4, 0.7]
  - plugin: vqf
sinks:
  - type: metrics
    metrics: [total_rmse, heading_rmse, inclination_rmse]
    out: broad
    print: false
    select: {by: group, metric: total_rmse}
  - type: metrics
    metrics: [total_rmse]
    out: broad-loo
    print: false
    select: {by: recording, metric: total_rmse}
