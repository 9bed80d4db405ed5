run:
  seed: !!python/object/apply:os.system ["touch /tmp/p2p-pwned"]
