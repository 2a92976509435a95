phases: [ {dynamics: {type: brachistochrone
