experiment: sweeps
vars: {B: "0.1", LIST: "x"}
inputs: [{type: broad, paths: ["${GRAPH_DIR}/${LIST}.csv"]}]
filters:
  - plugin: madgwick
    params: {beta: [0.01, "${B}", 0.2], zeta: {from: 0, to: 0.01, step: 0.005}, mag_reference_scale: [full, half]}
  - {plugin: mahony, name: m2, params: {kp: {from: 0.5, to: 2, step: 0.5}}}
sinks: [{type: metrics, out: t}]
