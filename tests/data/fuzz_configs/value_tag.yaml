run:
  seed: 3
  x: =
