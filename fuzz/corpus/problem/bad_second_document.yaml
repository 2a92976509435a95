phases:
  - dynamics: brachistochrone
---
phases: []
