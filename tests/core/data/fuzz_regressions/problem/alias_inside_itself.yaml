# expect: nested more than 200 levels deep (an alias inside the node it names?)
phases: &a [*a]
