run: !!set {a, b}
