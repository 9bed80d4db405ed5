run:
  seed: 
