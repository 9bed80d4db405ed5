run:
  heads: 1e400
