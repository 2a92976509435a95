# expect: nested more than 200 levels deep (an alias inside the node it names?)
robot: &r {model: go1.xml, feet: [a], more: *r}
gait: {cycle: [[a]]}
