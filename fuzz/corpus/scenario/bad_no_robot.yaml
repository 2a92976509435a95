gait: {cycle: [[FL_foot]]}
