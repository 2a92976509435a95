phases:
  - dynamics: {type: van_der_pol, mu: 1.0}
    segmnts: 4
    duration: 2
