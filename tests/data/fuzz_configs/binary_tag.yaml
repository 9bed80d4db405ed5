run:
  seed: !!binary aGVsbG8=
