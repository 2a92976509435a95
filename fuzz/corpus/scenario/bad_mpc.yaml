robot: {model: m.xml, feet: [a]}
gait: {cycle: [[a]]}
mpc: {rate: 0, hessian: newton}
duraton: 3
