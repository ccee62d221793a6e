# How well the paper filters' best parameters carry over to a new user. Each filter's main gains are swept
# on every recording of the development set (both users, with and without magnetic perturbation, the
# paper's 200 Hz alignment); the in-sample best set (the trial-agnostic good parameters, TAGP, chosen and
# scored on all recordings) is compared with the set chosen on one user and scored on the other, both ways
# (docs/graph.md, "Cross-validated selection"). The -cv table compares the filters by their out-of-fold
# scores only; docs/results-selection.md gives the figures.
#
#   attitude run configs/paper/selection.yaml
base: common.yaml
experiment: paper-selection
description: each paper filter's swept gains, chosen in sample (TAGP) and cross-validated by user.
inputs:
  - name: smartphones
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: own
filters:
  - {plugin: mahony, name: Mahony, params: {kp: [0.25, 0.5, 1, 2, 4], ki: [0, 0.3]}}
  - {plugin: madgwick, name: Madgwick, params: {beta: [0.02, 0.04, 0.08, 0.16, 0.32], zeta: 0.003, zeta_start_s: 10}}
  - {plugin: fourati, name: Fourati, params: {beta_high: [1.25, 2.5, 5, 10], beta_low: [0.25, 0.5, 1]}}
  - {plugin: martin, name: Martin, params: {ka: [0.35, 0.7, 1.4], kc: [0.05, 0.1, 0.2]}}
  - {plugin: choukroun, name: Choukroun, params: {sigma_acc: [0.15, 0.3, 0.6], sigma_mag: [0.15, 0.3, 0.6]}}
  - {plugin: renaudin, name: Renaudin, params: {acc_qsf_threshold: [1.96, 3.92, 7.84], mag_qsf_threshold: [3, 6, 12]}}
sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: table
    print: false
    select: {by: user, metric: qad_mean}
