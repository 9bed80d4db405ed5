? [run]
: {seed: 1}
