# robust's gate parameters on BROAD's 13 trials, chosen in sample and cross-validated by group (undisturbed
# against disturbed trials) and leaving one trial out, against VQF (the vqf plugin, one set). Scored as BROAD
# does. plugins/robust/README.md cites the tables.
#
#   attitude run configs/robust/selection-broad.yaml
experiment: robust-selection-broad
description: robust's gate parameters on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params: {mag_norm_tol: [10, 12, 15, 20], mag_clear_time: [2, 3, 4], mag_new_time: [0, 5]}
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
