# The smartphone benchmark of Michel et al. (PerCom 2017 / PMC 2018) on every recording found under its
# root: own calibration (magnetometer ellipsoid, Frosio accelerometer, static gyro bias), sensors held onto a
# 100 Hz grid, filters run in the magnetic-north ENU frame of Grenoble 2016-05-31 (WMM2015), estimates brought
# to true north, ground truth slerped from the 60 Hz Qualisys frames, scored over [0, 120] s after 5 s:
# mean QAD and mean |yaw|, |pitch|, |roll| errors per recording, and their mean over recordings.
#
#   attitude run configs/tyrex/benchmark.yaml
#
# The filters use the authors' parameters (docs/benchmark-protocol.md). Point TYREX_ROOT at the full public
# dataset (tyrex-team/benchmarks-attitude-smartphones/datasets, 126 recordings) to run all of it. Variants: benchmark-{40,10,2}hz.yaml, benchmark-raw.yaml, benchmark-os.yaml.
experiment: tyrex-benchmark
description: Michel et al.'s smartphone benchmark, 100 Hz, own calibration.

vars:
  DATASETS: {env: ATTITUDE_DATASETS, default: "${GRAPH_DIR}/../../../shared/datasets"}
  # The 84-recording development set once tools/dev-datasets.sh has unpacked it (the set-up does), else
  # the six recordings shipped unpacked; TYREX_ROOT picks any other copy (the public 126, say).
  TYREX_ROOT: {env: TYREX_ROOT, first_existing: ["${ATTITUDE_CACHE}/tyrex-dev/tyrex", "${DATASETS}/tyrex"]}
  RATE: "100"
  CALIBRATION: own
  OS_REFERENCE: code

inputs:
  - name: tyrex
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: ${RATE}
    calibration: ${CALIBRATION}
    window_s: [0, 120]
    skip_s: 5
    gaps: hold                     # the reference holds a sensor's last value across any gap (interp1 'previous')
    lost_frames: as_reference      # a sample beside a lost mocap frame scored as the reference does (docs/graph.md)
    os_attitude: ${OS_REFERENCE}   # the OS quaternion corrected as the authors' code does

filters:
  - {plugin: madgwick, name: Madgwick, params: {beta: 0.08, zeta: 0}}
  - {plugin: mahony, name: Mahony, params: {kp: 1, ki: 0, k_acc: 1, k_mag: 1}}
  - {plugin: fourati, name: Fourati, params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}}
  # The authors' Ekf propagates q (x) [1, dt w/2] and normalises only after the update (first_order_raw).
  - {plugin: ekf, name: Ekf, params: {propagation: first_order_raw}}
  - {plugin: choukroun, name: Choukroun}
  - {plugin: renaudin, name: Renaudin, params: {model: benchmark}}
  # The authors' technique (detect |m| outside 15 uT of the reference, wait 2 s, replay the last 3 s
  # without the magnetometer) around their EKF (state buffered after each update) and their observer
  # (state buffered before each update, gain 2 during the replay). The buffer keeps the states as first
  # computed. The EKF variant applies the oldest buffered sample twice at each replay (repeat_oldest), and its
  # replay loop leaves the last replayed sample's data for the current step (replay_overwrites_current).
  - plugin: ekf
    name: MichelEkfF
    params: {propagation: first_order_raw}
    gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: after, repeat_oldest: true, replay_overwrites_current: true}
  - plugin: fourati
    name: MichelObsF
    params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}
    gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: before, replay_params: {beta: 2}}
  - {plugin: os, name: OS}

sinks:
  - type: metrics
    metrics: [qad_mean, yaw_mean, pitch_mean, roll_mean]
    out: scores.csv
