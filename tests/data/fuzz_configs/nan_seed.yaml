run:
  seed: .nan
