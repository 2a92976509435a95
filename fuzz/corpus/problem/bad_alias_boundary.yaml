base: &b {dynamics: integrator, duration: 1}
phases: [*b, *b]
boundary: {type: difference, points: [{phase: 0, at: end}, {phase: 9, at: start}]}
