"""The fuzz corpus of hostile designs in ``tests/data/fuzz/``, and the code that wrote it
(``.venv/bin/python tests/fuzz_corpus.py`` writes it again).

Each file is a hostile design found by the fuzzing pass of issue #28, kept small: the bomb
describes 2^40 bricks in 4 KB. Files too big to commit (a chain 3,000 deep, JSON nested
100,000 deep) are made by the tests themselves with :func:`chain_mpd` and :func:`deep_json`.
"""

from __future__ import annotations

from pathlib import Path

CORPUS_DIR = Path(__file__).parent / "data" / "fuzz"
IDENTITY = "1 0 0 0 1 0 0 0 1"
BRICK = f"1 4 20 -24 20 {IDENTITY} 3003.dat"


def bomb_mpd(levels: int = 40) -> str:
    """``levels`` sub-files each including the next twice, one stacked on the other."""
    lines = ["0 FILE main.ldr", f"1 16 0 0 0 {IDENTITY} s0.ldr"]
    for i in range(levels):
        lines += [f"0 FILE s{i}.ldr", f"1 16 0 0 0 {IDENTITY} s{i + 1}.ldr",
                  f"1 16 0 -24 0 {IDENTITY} s{i + 1}.ldr"]
    lines += [f"0 FILE s{levels}.ldr", BRICK]
    return "\n".join(lines) + "\n"


def chain_mpd(depth: int) -> str:
    """A main model whose sub-files each include the next, ``depth`` deep, one brick at the end."""
    lines = ["0 FILE main.ldr", f"1 16 0 0 0 {IDENTITY} s0.ldr"]
    for i in range(depth):
        lines += [f"0 FILE s{i}.ldr", f"1 16 0 0 0 {IDENTITY} s{i + 1}.ldr"]
    lines += [f"0 FILE s{depth}.ldr", BRICK]
    return "\n".join(lines) + "\n"


def deep_json(depth: int) -> str:
    return '{"bricks": [{"h": 2, "w": 2, "x": 0, "y": 0, "z": 0}],\n"meta": {"a": ' + \
        "[" * depth + "]" * depth + "}}\n"


def one_brick_json(extra: str) -> str:
    return '{"bricks": [{"h": 2, "w": 2, "x": 0, "y": 0, "z": 0}],\n' + extra + "}\n"


CORPUS = {
    "bomb.mpd": bomb_mpd(),
    "chain100.mpd": chain_mpd(100),
    "loop.mpd": f"0 FILE a.ldr\n1 16 0 0 0 {IDENTITY} b.ldr\n0 FILE b.ldr\n"
                f"1 16 0 0 0 {IDENTITY} a.ldr\n",
    "overflow_rotation.mpd": "0 FILE main.ldr\n1 16 0 0 0 1e200 0 0 0 1 0 0 0 1 s.ldr\n"
                             "0 FILE s.ldr\n1 4 20 -24 20 1e200 0 0 0 1 0 0 0 1 3003.dat\n",
    "overflow_position.mpd": f"0 FILE main.ldr\n1 16 1e308 0 0 {IDENTITY} s.ldr\n"
                             f"0 FILE s.ldr\n1 4 1e308 -24 20 {IDENTITY} 3003.dat\n",
    "colour_minus_one.ldr": f"1 -1 20 -24 20 {IDENTITY} 3003.dat\n",
    "colour_huge.ldr": f"1 {'9' * 80} 20 -24 20 {IDENTITY} 3003.dat\n",
    "coords_1e20.ldr": f"1 4 1e20 -24 20 {IDENTITY} 3003.dat\n",
    "coords_inf.ldr": f"1 4 1e400 -24 20 {IDENTITY} 3003.dat\n",
    "layer_minus_2400000.ldr": f"{BRICK}\n1 4 20 57600000 20 {IDENTITY} 3003.dat\n",
    "int_5001_digits.json": '{"bricks": [{"h": 2, "w": 2, "x": ' + "1" * 5001 +
                            ', "y": 0, "z": 0}]}\n',
    "int_100_digits_in_meta.json": one_brick_json('"meta": {"seed": ' + "7" * 100 + "}"),
    "nested_100.json": deep_json(100),
    "nested_2000.json": deep_json(2000),
    "lone_surrogate_source.json": one_brick_json('"source": "a chair \\ud800"'),
    "nan.json": one_brick_json('"meta": {"a": NaN}'),
    "float_1e400.json": one_brick_json('"meta": {"a": 1e400}'),
    "coords_range.json": '{"bricks": [{"h": 2, "w": 2, "x": 5000, "y": 0, "z": 0}]}\n',
    "colour_minus_one.json": '{"bricks": [{"h": 2, "w": 2, "x": 0, "y": 0, "z": 0, '
                             '"color": -1}]}\n',
    "kind_nested.json": '{"kind": ' + "[" * 30 + "]" * 30 + ', "bricks": []}\n',
    "bricks_not_list.json": '{"bricks": {"h": 2}}\n',
    "top_level_list.json": "[1, 2, 3]\n",
    "huge_coordinate.txt": "2x2 (0,0,99999)\n",
    "negative.txt": "2x2 (-1,0,0)\n",
}


def main() -> None:
    for name, text in CORPUS.items():
        (CORPUS_DIR / name).write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
