robot: {model: m.xml, feet: [a, b]}
gait: {cycle: a, phase_duration: 0}
