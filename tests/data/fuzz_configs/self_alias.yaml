run: &r
  x: *r
