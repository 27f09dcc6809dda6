"""Map file formats: real files from ../shared/data, round trips, and bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from imipath.errors import MapError, MapFormatError
from imipath.grid.formats import (
    FORMATS,
    MPD_SPLITS,
    detect_format,
    load_map,
    parse_ascii,
    parse_imipath_txt,
    parse_movingai_map,
    read_mpd_split,
    read_png,
    to_ascii,
    write_ascii,
    write_movingai_map,
)

BLOCKED_LETTERS = set("@OTW")


def _movingai_text(rows: list[str], *, height: int | None = None, width: int | None = None) -> str:
    h = len(rows) if height is None else height
    w = len(rows[0]) if width is None else width
    return f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n"


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


# ---------------------------------------------------------------------------------------------
# ASCII
# ---------------------------------------------------------------------------------------------


def test_parse_ascii_marks_hash_and_at_as_blocked() -> None:
    grid = parse_ascii("..#\n@..\n")
    assert grid.dtype == np.bool_
    assert grid.shape == (2, 3)
    assert grid.tolist() == [[False, False, True], [True, False, False]]


def test_parse_ascii_ignores_indentation_blank_edges_and_crlf() -> None:
    text = """
        .#.
        ...
        #..

    """
    grid = parse_ascii(text)
    assert grid.shape == (3, 3)
    assert np.argwhere(grid).tolist() == [[0, 1], [2, 0]]
    assert np.array_equal(parse_ascii(".#.\r\n...\r\n#..\r\n"), grid)


def test_to_ascii_renders_rows_top_down() -> None:
    grid = np.array([[0, 1], [0, 0], [1, 1]], dtype=bool)
    assert to_ascii(grid) == ".#\n..\n##"


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 9))))
def test_ascii_round_trip(grid: np.ndarray) -> None:
    assert np.array_equal(parse_ascii(to_ascii(grid)), grid)


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 9))))
def test_movingai_text_round_trip(grid: np.ndarray) -> None:
    rows = ["".join("@" if b else "." for b in row) for row in grid]
    assert np.array_equal(parse_movingai_map(_movingai_text(rows)), grid)


def test_parse_ascii_ragged_rows_name_the_line() -> None:
    with pytest.raises(MapFormatError, match=r"<string>:3: row has 2 cells, expected 3"):
        parse_ascii("...\n.#.\n..\n")


def test_parse_ascii_unknown_character_names_line_and_column() -> None:
    with pytest.raises(MapFormatError, match=r":2: unknown character 'x' in column 2"):
        parse_ascii("...\n.x.\n")


def test_parse_ascii_empty_text_is_an_error() -> None:
    with pytest.raises(MapFormatError, match="empty map"):
        parse_ascii("\n  \n")


def test_parse_ascii_interior_blank_line_is_ragged() -> None:
    with pytest.raises(MapFormatError, match=":2: row has 0 cells"):
        parse_ascii("..\n\n..\n")


# ---------------------------------------------------------------------------------------------
# MovingAI text
# ---------------------------------------------------------------------------------------------


def test_movingai_terrain_letters() -> None:
    grid = parse_movingai_map(_movingai_text([".GS@", "OTW."]))
    assert grid.tolist() == [[False, False, False, True], [True, True, True, False]]


def test_movingai_crlf_equals_lf() -> None:
    text = _movingai_text(["..@", "@.."])
    crlf = text.replace("\n", "\r\n")
    assert np.array_equal(parse_movingai_map(crlf), parse_movingai_map(text))


def test_movingai_header_fields_in_any_order() -> None:
    text = "type octile\nwidth 3\nheight 1\nmap\n.@.\n"
    assert parse_movingai_map(text).tolist() == [[False, True, False]]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("type octile\nheight 2\nmap\n..\n..\n", r":3: MovingAI header lacks width"),
        ("type octile\nheight two\nwidth 2\nmap\n..\n..\n", r"height 'two' is not a positive"),
        ("type octile\nheight 0\nwidth 2\nmap\n", r"height '0' is not a positive"),
        ("type hex\nheight 1\nwidth 2\nmap\n..\n", r"map type 'hex' is not supported"),
        ("type octile\nheight 1\nwidth 2\n..\n", r":4: malformed MovingAI header line '\.\.'"),
        ("type octile\nheight 1\nwidth 2\n", r"header has no 'map' line"),
        ("type octile\nheight 1\nheight 1\nwidth 2\nmap\n..\n", r":3: header field 'height'"),
        ("..\n..\n", r":1: malformed MovingAI header"),
    ],
)
def test_movingai_malformed_header(text: str, message: str) -> None:
    with pytest.raises(MapFormatError, match=message):
        parse_movingai_map(text, source="bad.map")


def test_movingai_too_few_rows() -> None:
    with pytest.raises(MapFormatError, match=r"bad.map:6: expected 3 rows after 'map'.*found 2"):
        parse_movingai_map(_movingai_text(["..", ".."], height=3), source="bad.map")


def test_movingai_too_many_rows_points_at_the_first_extra_row() -> None:
    with pytest.raises(MapFormatError, match=r"bad.map:7: expected 2 rows.*found 3"):
        parse_movingai_map(_movingai_text(["..", "..", ".."], height=2), source="bad.map")


def test_movingai_wrong_row_width() -> None:
    text = _movingai_text(["...", "..", "..."])
    with pytest.raises(MapFormatError, match=r"bad.map:6: row has 2 cells, expected 3"):
        parse_movingai_map(text, source="bad.map")


def test_movingai_unknown_letter_names_path_and_line(tmp_path: Path) -> None:
    path = _write(tmp_path, "bad.map", _movingai_text(["...", "..X"]))
    with pytest.raises(MapFormatError, match=rf"{path}:6: unknown character 'X' in column 3"):
        load_map(path)


# ---------------------------------------------------------------------------------------------
# Writers and round trips through files
# ---------------------------------------------------------------------------------------------


@pytest.fixture
def sample_grid() -> np.ndarray:
    rng = np.random.default_rng(7)
    grid = rng.random((7, 11)) < 0.3
    grid[0, 0] = grid[-1, -1] = False
    return grid


def test_write_ascii_round_trip(tmp_path: Path, sample_grid: np.ndarray) -> None:
    path = write_ascii(tmp_path / "m.txt", sample_grid)
    assert path.read_text().endswith("\n")
    assert detect_format(path) == "ascii"
    assert np.array_equal(load_map(path), sample_grid)


def test_write_movingai_round_trip(tmp_path: Path, sample_grid: np.ndarray) -> None:
    path = write_movingai_map(tmp_path / "m.map", sample_grid)
    assert path.read_text().startswith("type octile\nheight 7\nwidth 11\nmap\n")
    assert np.array_equal(load_map(path), sample_grid)


def test_writers_replace_atomically_and_leave_no_temp_files(
    tmp_path: Path, sample_grid: np.ndarray
) -> None:
    target = tmp_path / "m.map"
    target.write_text("old content")
    write_movingai_map(target, sample_grid)
    write_ascii(tmp_path / "m.txt", ~sample_grid)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.map", "m.txt"]
    assert np.array_equal(load_map(target), sample_grid)
    assert np.array_equal(load_map(tmp_path / "m.txt"), ~sample_grid)


def test_failed_write_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "m.map"
    target.write_text("old content")
    with pytest.raises(MapError):
        write_movingai_map(target, np.zeros((2, 2, 2), dtype=bool))
    assert target.read_text() == "old content"
    assert [p.name for p in tmp_path.iterdir()] == ["m.map"]


def test_txt_sniffing(tmp_path: Path) -> None:
    movingai = _write(tmp_path, "a.txt", _movingai_text([".@"]))
    authors = _write(tmp_path, "b.txt", "1 0\n1 1\n")
    ascii_ = _write(tmp_path, "c.txt", ".#\n..\n")
    assert [detect_format(p) for p in (movingai, authors, ascii_)] == [
        "movingai",
        "imipath",
        "ascii",
    ]
    assert load_map(movingai).tolist() == [[False, True]]
    assert load_map(authors).tolist() == [[False, True], [False, False]]
    assert load_map(ascii_).tolist() == [[False, True], [False, False]]


def test_explicit_format_overrides_the_extension(tmp_path: Path) -> None:
    path = _write(tmp_path, "odd.dat", "1 1 0\n")
    assert load_map(path, format="imipath").tolist() == [[False, False, True]]


def test_imipath_text_errors() -> None:
    with pytest.raises(MapFormatError, match=r":2: token '2' in column 3 is not 0 or 1"):
        parse_imipath_txt("1 1 1\n1 0 2\n")
    with pytest.raises(MapFormatError, match=r":2: row has 2 cells, expected 3"):
        parse_imipath_txt("1 1 1\n1 0\n")


# ---------------------------------------------------------------------------------------------
# numpy files
# ---------------------------------------------------------------------------------------------


def test_npy_bool_and_int(tmp_path: Path, sample_grid: np.ndarray) -> None:
    np.save(tmp_path / "b.npy", sample_grid)
    np.save(tmp_path / "i.npy", sample_grid.astype(np.uint8))
    for name in ("b.npy", "i.npy"):
        grid = load_map(tmp_path / name)
        assert grid.dtype == np.bool_
        assert np.array_equal(grid, sample_grid)


@pytest.mark.parametrize(
    ("array", "message"),
    [(np.zeros((2, 2, 2)), "2-D array"), (np.full((2, 2), 2), "only 0 \\(free\\) and 1")],
)
def test_npy_invalid_grids(tmp_path: Path, array: np.ndarray, message: str) -> None:
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(MapFormatError, match=f"{path}: .*{message}"):
        load_map(path)


def test_npz_single_array_and_map_key(tmp_path: Path, sample_grid: np.ndarray) -> None:
    np.savez(tmp_path / "one.npz", sample_grid)
    np.savez(tmp_path / "keyed.npz", map=sample_grid, other=np.arange(3))
    assert detect_format(tmp_path / "one.npz") == "npz"
    assert np.array_equal(load_map(tmp_path / "one.npz"), sample_grid)
    assert np.array_equal(load_map(tmp_path / "keyed.npz"), sample_grid)


def test_npz_several_arrays_without_map_key(tmp_path: Path) -> None:
    path = tmp_path / "two.npz"
    np.savez(path, a=np.zeros((2, 2)), b=np.ones((2, 2)))
    with pytest.raises(MapFormatError, match="holds 2 arrays \\(a, b\\) and none named 'map'"):
        load_map(path)


def test_corrupt_npz(tmp_path: Path) -> None:
    path = _write(tmp_path, "junk.npz", b"not a zip file")
    with pytest.raises(MapFormatError, match="cannot read as numpy archive"):
        load_map(path)


# ---------------------------------------------------------------------------------------------
# Images
# ---------------------------------------------------------------------------------------------


def test_png_threshold_is_inclusive(tmp_path: Path) -> None:
    levels = np.array([[0, 127, 128, 255]], dtype=np.uint8)
    path = tmp_path / "g.png"
    Image.fromarray(levels, mode="L").save(path)
    assert load_map(path).tolist() == [[True, True, False, False]]
    assert load_map(path, threshold=200).tolist() == [[True, True, True, False]]
    assert load_map(path, threshold=1).tolist() == [[True, False, False, False]]


def test_png_rgba_uses_luminance_and_transparent_is_blocked(tmp_path: Path) -> None:
    rgba = np.array(
        [[[255, 255, 255, 255], [255, 255, 255, 0], [0, 0, 255, 255], [0, 255, 0, 255]]],
        dtype=np.uint8,
    )
    path = tmp_path / "c.png"
    Image.fromarray(rgba, mode="RGBA").save(path)
    # white opaque free; white transparent blocked; blue (lum 29) blocked; green (lum 150) free
    assert load_map(path).tolist() == [[False, True, True, False]]


def test_png_bad_threshold_and_corrupt_file(tmp_path: Path) -> None:
    path = tmp_path / "g.png"
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8), mode="L").save(path)
    for bad in (0, 256, 1.5):
        with pytest.raises(MapFormatError, match="threshold must be"):
            read_png(path, threshold=bad)  # type: ignore[arg-type]
    junk = _write(tmp_path, "junk.png", b"\x89PNG broken")
    with pytest.raises(MapFormatError, match="cannot read as an image"):
        load_map(junk)


# ---------------------------------------------------------------------------------------------
# load_map front door errors
# ---------------------------------------------------------------------------------------------


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MapFormatError, match="no such file: .*nope.map"):
        load_map(tmp_path / "nope.map")


def test_unknown_extension_lists_formats(tmp_path: Path) -> None:
    path = _write(tmp_path, "m.xyz", "..\n")
    with pytest.raises(MapFormatError, match="unknown map extension '.xyz'") as info:
        load_map(path)
    for name in FORMATS:
        assert name in str(info.value)


def test_unknown_format_name_lists_formats(tmp_path: Path) -> None:
    path = _write(tmp_path, "m.txt", "..\n")
    with pytest.raises(MapFormatError, match="unknown map format 'bmp'; supported formats: ascii"):
        load_map(path, format="bmp")


def test_directory_and_binary_text(tmp_path: Path) -> None:
    with pytest.raises(MapFormatError, match="not a file"):
        load_map(tmp_path)
    path = _write(tmp_path, "b.map", b"\xff\xfe\x00binary")
    with pytest.raises(MapFormatError, match="not a text file"):
        load_map(path)


def test_map_formats_describe_every_format() -> None:
    assert set(FORMATS) == {"ascii", "movingai", "imipath", "mpd", "png", "npy", "npz"}
    assert all(f.description and f.extensions for f in FORMATS.values())


# ---------------------------------------------------------------------------------------------
# Real files in ../shared/data
# ---------------------------------------------------------------------------------------------


def _movingai_files(shared: Path) -> list[Path]:
    files = sorted((shared / "movingai").glob("*.map"))
    assert len(files) >= 20
    return files


def test_every_movingai_map_loads(shared_data: Path) -> None:
    for path in _movingai_files(shared_data):
        lines = path.read_text().splitlines()
        height, width = int(lines[1].split()[1]), int(lines[2].split()[1])
        body = "".join(lines[4 : 4 + height])
        grid = load_map(path)
        assert grid.dtype == np.bool_ and grid.flags.c_contiguous
        assert grid.shape == (height, width), path.name
        assert int(grid.sum()) == sum(ch in BLOCKED_LETTERS for ch in body), path.name
        assert 0 <= grid.mean() < 0.8, path.name


def test_known_movingai_maps(shared_data: Path) -> None:
    folder = shared_data / "movingai"
    empty = load_map(folder / "empty-8-8.map")
    assert empty.shape == (8, 8) and not empty.any()
    den = load_map(folder / "den312d.map")
    assert den.shape == (81, 65)  # height 81 rows, width 65 cols
    maze = load_map(folder / "maze512-32-9.map")
    assert maze.shape == (512, 512)
    assert maze[0].all() and not maze[1, 1:10].any()


def test_berlin_crlf_equals_lf(shared_data: Path) -> None:
    folder = shared_data / "movingai"
    assert b"\r\n" in (folder / "Berlin_1_256_crlf.map").read_bytes()
    lf = load_map(folder / "Berlin_1_256.map")
    crlf = load_map(folder / "Berlin_1_256_crlf.map")
    assert lf.shape == (256, 256)
    assert np.array_equal(lf, crlf)


def test_authors_text_maps(shared_data: Path) -> None:
    files = sorted((shared_data / "imipath_official_maps").glob("*.txt"))
    assert len(files) > 1000
    for path in files[:: max(1, len(files) // 60)]:
        tokens = path.read_text().split()
        grid = load_map(path)
        assert detect_format(path) == "imipath"
        assert grid.shape == (10, 10), path.name
        assert int(grid.sum()) == tokens.count("0"), path.name
    free = load_map(shared_data / "imipath_official_maps" / "1.txt")
    assert not free.any()


def test_authors_text_map_orientation(shared_data: Path) -> None:
    path = shared_data / "imipath_official_maps" / "AlternatingGaps1_0.txt"
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    grid = load_map(path)
    for r, row in enumerate(rows):
        for c, token in enumerate(row):
            assert grid[r, c] == (token == "0")


def test_mpd_npz_each_split(shared_data: Path) -> None:
    path = shared_data / "mpd32" / "mazes_032_moore_c8.npz"
    assert detect_format(path) == "mpd"
    with np.load(path) as raw:
        for split, key, n in (
            ("train", "arr_0", 800),
            ("validation", "arr_4", 100),
            ("test", "arr_8", 100),
        ):
            assert MPD_SPLITS[split] == key
            maps = read_mpd_split(path, split)
            assert maps.shape == (n, 32, 32) and maps.dtype == np.bool_
            assert np.array_equal(maps, raw[key] == 0)
            last = load_map(path, split=split, index=n - 1)
            assert np.array_equal(last, raw[key][n - 1] == 0)
            assert 0.02 < maps.mean() < 0.6


def test_mpd_default_is_first_test_map(shared_data: Path) -> None:
    path = shared_data / "mpd32" / "forest_032_moore_c8.npz"
    with np.load(path) as raw:
        expected = raw["arr_8"][0] == 0
    assert np.array_equal(load_map(path), expected)


def test_every_mpd_file_detected(shared_data: Path) -> None:
    files = sorted((shared_data / "mpd32").glob("*.npz"))
    assert len(files) == 8
    assert {detect_format(p) for p in files} == {"mpd"}


def test_mpd_bad_index_and_split(shared_data: Path) -> None:
    path = shared_data / "mpd32" / "mazes_032_moore_c8.npz"
    with pytest.raises(MapFormatError, match=r"index 100 is out of range.*valid indices are 0..99"):
        load_map(path, index=100)
    with pytest.raises(MapFormatError, match=r"valid indices are 0..799"):
        load_map(path, split="train", index=-1)
    with pytest.raises(MapFormatError, match="unknown split 'dev'; choose one of train"):
        load_map(path, split="dev")
    with pytest.raises(MapFormatError, match="use format='mpd'"):
        load_map(path, format="npz")


def test_png_rgba_single_bugtrap(shared_data: Path) -> None:
    path = shared_data / "motion_planning_datasets" / "single_bugtrap" / "test" / "900.png"
    with Image.open(path) as image:
        assert image.mode == "RGBA"
        raw = np.asarray(image)
    grid = load_map(path)
    assert grid.shape == (201, 201)
    assert np.array_equal(grid, raw[..., 0] < 128)
    assert 0.01 < grid.mean() < 0.5


def test_png_grey_families(shared_data: Path) -> None:
    root = shared_data / "motion_planning_datasets"
    families = sorted(p.name for p in root.iterdir() if p.is_dir())
    assert len(families) == 8
    for family in families:
        for split in ("train", "validation", "test"):
            path = sorted((root / family / split).glob("*.png"))[0]
            grid = load_map(path)
            with Image.open(path) as image:
                grey = np.asarray(image.convert("L"))
            assert grid.shape == (201, 201)
            assert np.array_equal(grid, grey < 128), path
