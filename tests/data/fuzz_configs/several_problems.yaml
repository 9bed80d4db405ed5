run:
  seed: -1
  heads: 0
  seeed: 3
ranker: 7
