# robust's heading random walk while the field is not used (mag_reject_noise) on BROAD's 13 trials, chosen in
# sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial out, against
# VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Heading random walk while
# the field is rejected") cites the tables.
#
#   attitude run configs/robust/selection-reject-broad.yaml
experiment: robust-selection-reject-broad
description: robust's heading random walk while the field is rejected, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params: {mag_reject_noise: [0, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05, 0.07]}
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
