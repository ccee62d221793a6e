# How often robust runs its measurement updates (update_every: the tilt, zero-rate and heading updates on the
# samples folded in since the last one, the cost of issue 13 part 6) on BROAD's 13 trials (286 Hz), chosen in
# sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial out, against
# VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Update cost") cites the tables.
#
#   attitude run configs/robust/selection-update-broad.yaml
experiment: robust-selection-update-broad
description: robust's measurement-update interval on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - plugin: robust
    params: {update_every: [0, 0.01, 0.02, 0.03, 0.05]}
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
