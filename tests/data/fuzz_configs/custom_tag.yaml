generator: !custom {name: procedural}
