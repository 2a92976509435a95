robot: {model: m.xml, feet: [a]}
gait: {cycle: [[a]]}
terrain: {steps: [{x: 1, height: 0.1}, {x: 0.5, height: 0.2}]}
