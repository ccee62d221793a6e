base: vars.yaml
experiment: bv
inputs: [{type: broad, paths: ["${B}/x.csv"]}]
filters: [{plugin: madgwick, params: {beta: [0.1, 0.2], zeta: [0, 0.003]}}]
sinks: [{type: estimates, dir: est}]
