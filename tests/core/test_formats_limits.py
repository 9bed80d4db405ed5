"""The readers' bounds: bytes read, file kinds, bricks while sub-files expand, nesting,
numbers and value ranges, each one FormatError line naming the file and line."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from fuzz_corpus import CORPUS_DIR, chain_mpd, deep_json

from p2p_core.bricks import BrickDesign
from p2p_core.errors import FormatError
from p2p_core.formats import load_design, parse_design_text, save_design
from p2p_core.formats.limits import MAX_BRICKS
from p2p_core.formats.registry import read_design_file

EXPECTED = {
    "bomb.mpd": ("bomb.mpd:74:", f"more than {MAX_BRICKS:,} bricks"),
    "chain100.mpd": ("chain100.mpd:128:", "nest deeper than 64 levels"),
    "loop.mpd": ("loop.mpd:4:", "includes itself"),
    "overflow_rotation.mpd": ("overflow_rotation.mpd:4:", "not a multiple of 90 degrees"),
    "overflow_position.mpd": ("overflow_position.mpd:4:", "off the stud grid"),
    "colour_minus_one.ldr": ("colour_minus_one.ldr:1:", "colour -1 is not an LDraw colour"),
    "colour_huge.ldr": ("colour_huge.ldr:1:", "longer than 64 characters"),
    "coords_1e20.ldr": ("coords_1e20.ldr:1:", "brick 0 (3003.dat): x: Input should be less"),
    "coords_inf.ldr": ("coords_inf.ldr:1:", "non-finite"),
    "layer_minus_2400000.ldr": ("layer_minus_2400000.ldr:1:",
                                "brick 0 (3003.dat): z: Input should be less than 4096"),
    "int_5001_digits.json": ("int_5001_digits.json:1:", "integer of more than 64 digits"),
    "int_100_digits_in_meta.json": ("int_100_digits_in_meta.json:2:", "more than 64 digits"),
    "nested_100.json": ("nested_100.json:2:", "nested deeper than 64 levels"),
    "nested_2000.json": ("nested_2000.json:2:", "nested deeper than 64 levels"),
    "lone_surrogate_source.json": ("lone_surrogate_source.json:2:", "lone surrogate"),
    "nan.json": ("nan.json:2:", "NaN is not a JSON number"),
    "float_1e400.json": ("float_1e400.json:2:", "too large to be finite"),
    "coords_range.json": ("coords_range.json:", "brick 0: x: Input should be less than 4096"),
    "colour_minus_one.json": ("colour_minus_one.json:", "brick 0: color: Input should be"),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_hostile_file_of_the_corpus_is_one_line_naming_file_and_line(name: str) -> None:
    where, reason = EXPECTED[name]
    with pytest.raises(FormatError) as caught:
        load_design(CORPUS_DIR / name)
    message = str(caught.value)
    assert message.startswith(f"{CORPUS_DIR}/{where} "), message
    assert reason in message and "\n" not in message


def test_the_mpd_bomb_stops_at_the_callers_brick_limit() -> None:
    text = (CORPUS_DIR / "bomb.mpd").read_text()
    with pytest.raises(FormatError, match=r"^up\.mpd:\d+: more than 2,000 bricks"):
        parse_design_text(text, ".mpd", source="up.mpd", max_bricks=2000)


def test_shared_sub_files_still_expand_in_full_under_the_limit() -> None:
    # 2^6 copies of one brick, stacked by the second include of every level
    text = (CORPUS_DIR / "bomb.mpd").read_text()
    levels = text.replace("s40.ldr", "s6.ldr").split("0 FILE s6.ldr")[0] + \
        "0 FILE s6.ldr\n1 4 20 -24 20 1 0 0 0 1 0 0 0 1 3003.dat\n"
    design = parse_design_text(levels, ".mpd", source="six.mpd").design
    assert len(design.bricks) == 64
    assert sorted({b.z for b in design.bricks}) == list(range(7))


def test_a_sub_file_chain_3000_deep_is_a_refusal_not_a_recursion_error() -> None:
    with pytest.raises(FormatError, match=r"^chain\.mpd:\d+: sub-files nest deeper than 64"):
        parse_design_text(chain_mpd(3000), ".mpd", source="chain.mpd")
    design = parse_design_text(chain_mpd(60), ".mpd", source="ok.mpd").design
    assert [b.to_text() for b in design.bricks] == ["2x2 (0,0,0)"]


def test_json_nested_100000_deep_is_a_refusal_naming_the_line() -> None:
    with pytest.raises(FormatError, match=r"^deep\.json:2: nested deeper than 64 levels$"):
        parse_design_text(deep_json(100_000), ".json", source="deep.json")


def test_brick_counts_over_the_limit_are_refused_in_every_format() -> None:
    with pytest.raises(FormatError, match=r"^t\.txt:4: more than 3 bricks"):
        parse_design_text("2x2 (0,0,0)\n" * 5, ".txt", source="t.txt", max_bricks=3)
    bricks = ", ".join(['{"h": 1, "w": 1, "x": 0, "y": 0, "z": 0}'] * 4)
    with pytest.raises(FormatError, match=r"^t\.json: more than 3 bricks"):
        parse_design_text(f'{{"bricks": [{bricks}]}}', ".json", source="t.json", max_bricks=3)


def test_a_design_symlinked_to_dev_zero_is_refused_without_reading(tmp_path: Path) -> None:
    link = tmp_path / "zero.ldr"
    link.symlink_to("/dev/zero")
    with pytest.raises(FormatError, match=r"zero\.ldr: is a character device, not a regular"):
        read_design_file(link)


def test_a_fifo_is_refused_at_once_instead_of_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    with pytest.raises(FormatError, match=r"pipe\.txt: is a named pipe \(FIFO\)"):
        read_design_file(fifo)


def test_a_file_whose_size_says_nothing_is_read_only_up_to_the_limit(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    # /proc files report st_size 0: the reader counts what it reads instead
    import p2p_core.formats.registry as registry

    monkeypatch.setattr(registry, "MAX_FILE_BYTES", 100)
    path = tmp_path / "long.txt"
    path.write_text("2x2 (0,0,0)\n" * 20)
    with pytest.raises(FormatError, match=r"long\.txt: file is 0 MB, over the .* MiB limit"):
        read_design_file(path)
    status = Path("/proc/self/status")
    if status.is_file():
        with pytest.raises(FormatError, match=r"status: file is over the .* MiB limit"):
            read_design_file(status)


def test_a_lone_surrogate_never_reaches_a_file_we_write(tmp_path: Path) -> None:
    good = tmp_path / "good.json"
    save_design(BrickDesign.model_validate({"bricks": [{"h": 2, "w": 2, "x": 0, "y": 0,
                                                         "z": 0}], "source": "a chair é"}),
                good)
    assert load_design(good).design.source == "a chair é"  # real non-ASCII text is kept
    with pytest.raises(FormatError, match="lone surrogate"):
        load_design(CORPUS_DIR / "lone_surrogate_source.json")


def test_artifact_files_get_the_same_bounds(tmp_path: Path) -> None:
    """``--sequence FILE``, ``p2p simulate PLAN`` and the web app read artifacts the same way."""
    fifo = tmp_path / "seq.json"
    os.mkfifo(fifo)
    with pytest.raises(FormatError, match=r"seq\.json: is a named pipe"):
        BrickDesign.load(fifo)
    deep = tmp_path / "design.json"
    deep.write_text(deep_json(100_000))
    with pytest.raises(FormatError, match=r"design\.json:2: nested deeper than 64 levels"):
        BrickDesign.load(deep)
