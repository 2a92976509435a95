# expect: a problem file must be a map of keys
- 42
,