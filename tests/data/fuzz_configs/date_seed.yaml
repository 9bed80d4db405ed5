run:
  seed: 2024-01-01
