# expect: missing required key 'robot'
,robot:
  model: ../../models/go1/go1.xm, RR_foot, RL
pu_foo pshesth
] 