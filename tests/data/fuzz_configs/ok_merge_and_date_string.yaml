run: {out_dir: 2024-01-01, world: &w {x: 20, y: 20, z: 20}}
ranker:
  <<: {name: physical}
