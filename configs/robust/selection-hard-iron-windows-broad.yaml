# robust's hard-iron estimator's windows (hard_iron_window, hard_iron_min_rate, hard_iron_norm_tol) on BROAD's 13
# trials, chosen in sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial
# out, against VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Hard iron learnt
# online") cites the tables.
#
#   attitude run configs/robust/selection-hard-iron-windows-broad.yaml
experiment: robust-selection-hard-iron-windows-broad
description: robust's hard-iron estimator's windows, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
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
      hard_iron_window: [0.02, 0.04, 0.1]
      hard_iron_min_rate: [0.15, 0.3, 0.6]
      hard_iron_norm_tol: [3, 5, 10]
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
