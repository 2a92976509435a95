robot: {model: ../../models/go1/go1.xml, feet: &f [FR_foot, FL_foot, RR_foot, RL_foot]}
gait: {cycle: [*f]}
