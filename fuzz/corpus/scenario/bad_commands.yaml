robot: {model: m.xml, feet: [a]}
gait: {cycle: [[a]]}
commands: [{time: 1, gait: {cycle: [[b]]}}]
pushes: [{time: 0, duration: 0.1, force: [1, 2]}]
wbc: {kp_base: -1}
