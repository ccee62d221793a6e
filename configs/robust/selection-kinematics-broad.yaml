# robust's field-kinematics windows: the latency estimator's (mag_delay_window, mag_delay_min_rate) and the hard-
# iron estimator's rate limit (hard_iron_max_rate) on BROAD's 13 trials, chosen in sample and cross-validated by
# group (undisturbed against disturbed trials) and leaving one trial out, against VQF (the vqf plugin, one set).
# Scored as BROAD does. plugins/robust/README.md ("Hard iron learnt online") cites the tables.
#
#   attitude run configs/robust/selection-kinematics-broad.yaml
experiment: robust-selection-kinematics-broad
description: robust's field-kinematics windows, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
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
      mag_delay_window: [0.03, 0.05, 0.1]
      mag_delay_min_rate: [0.25, 0.5, 1]
      hard_iron_max_rate: [2, 3, 5]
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
