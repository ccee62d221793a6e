# The same question on BROAD's trials: each filter's gains swept, the in-sample best set (BROAD's
# trial-agnostic good parameters, TAGP) against the set chosen on the undisturbed trials and scored on the
# disturbed ones, and the other way round (by: group), and leaving one trial out (second sink). Scored as
# BROAD does (total RMSE over the movement phases). docs/results-selection.md gives the figures.
#
#   attitude run configs/paper/selection-broad.yaml
experiment: paper-selection-broad
description: each filter's swept gains on BROAD, chosen in sample (TAGP) and cross-validated by group and by trial.
vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
inputs:
  - name: broad
    type: broad
    paths: ["${DATASETS}/broad/mat/*.mat"]
    fallback: ["${GRAPH_DIR}/../../datasets/broad/*.mat"]
filters:
  - {plugin: madgwick, name: Madgwick, params: {beta: {from: 0.02, to: 0.3, step: 0.02}, zeta: 0}}
  - {plugin: mahony, name: Mahony, params: {kp: [0.25, 0.5, 0.74, 1, 2], ki: [0, 0.0012, 0.01], mag_reference: measured}}
  - {plugin: fourati, name: Fourati, params: {beta_high: [1.25, 2.5, 5, 10], beta_low: [0.25, 0.5, 1]}}
  - {plugin: martin, name: Martin, params: {ka: [0.35, 0.7, 1.4], kc: [0.05, 0.1, 0.2]}}
  - {plugin: choukroun, name: Choukroun, params: {sigma_acc: [0.15, 0.3, 0.6], sigma_mag: [0.15, 0.3, 0.6]}}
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
