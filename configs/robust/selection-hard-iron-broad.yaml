# robust's online hard-iron estimate (hard_iron_prior, 0 = off) and the speed weighting of its windows
# (hard_iron_speed, hard_iron_speed_tau; speed 0 = off) on BROAD's 13 trials,
# chosen in sample and cross-validated by group (undisturbed against disturbed trials) and leaving one trial
# out, against VQF (the vqf plugin, one set). Scored as BROAD does. plugins/robust/README.md ("Hard iron learnt
# online") cites the tables.
#
#   attitude run configs/robust/selection-hard-iron-broad.yaml
experiment: robust-selection-hard-iron-broad
description: robust's online hard-iron estimate and the speed weighting of its windows, on BROAD, chosen in sample and cross-validated by group and by trial, against VQF.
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
      hard_iron_prior: [0, 2, 5, 10]
      hard_iron_speed: [0, 0.1, 0.2, 0.4]
      hard_iron_speed_tau: [0.5, 1]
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
