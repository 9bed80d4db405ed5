run:
  "seed\nheads": 3
