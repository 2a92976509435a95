# expect: a second YAML document (after '---')
phases:
  - dynamics: brachistochrone
---
phases: []
