run:
  seed: !!int x
  heads: !!bool maybe
