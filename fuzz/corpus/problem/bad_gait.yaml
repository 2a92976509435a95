schedule: {type: gait, dynamics: {type: centroidal, model: ../models/go1/go1.xml, feet: [FR_foot, nowhere]}, gait: hop, cycles: 0}
