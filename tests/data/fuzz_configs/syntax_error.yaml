run:
  seed: [1,
  heads: 2
