"""Map file formats: readers, writers and one :func:`load_map` front door.

Every reader returns a validated occupancy grid: a C-contiguous ``bool`` array ``(H, W)``,
``True`` = blocked, row 0 at the top. Sources that store ``1 = free`` are inverted here, once.

Supported formats (the keys of :data:`FORMATS`, a registry: :func:`register_format` adds one with
its reader, writer, extensions and help text, and every command then reads it):

- ``ascii``: one text row per map row, ``.`` free, ``#`` or ``@`` blocked.
- ``movingai``: MovingAI ``.map`` files: a header ``type octile`` / ``height H`` / ``width W`` /
  ``map`` followed by ``H`` rows of ``W`` terrain letters. Passable: ``.`` ``G`` (ground) and ``S``
  (swamp). Blocked: ``@`` ``O`` (out of bounds), ``T`` (trees) and ``W`` (water). Water is
  passable only from water in the MovingAI rules; a bool grid cannot say that, so it counts as
  blocked. CRLF line ends are accepted.
- ``imipath``: the ImiPath authors' text maps: rows of space-separated ``1`` (free) / ``0``
  (obstacle).
- ``mpd``: the MP dataset ``.npz`` of Yonetani et al. (keys ``arr_0`` .. ``arr_11``; maps
  ``(N, H, W)`` with ``1 = free`` in ``arr_0`` (train), ``arr_4`` (validation), ``arr_8`` (test)).
  One map is picked with ``split`` and ``index``.
- ``png``: an image, read with Pillow; a pixel is free when its grey level is ``>= threshold``.
  Colour images use the ITU-R 601 luminance of RGB. Transparency is composited over black, so a
  fully transparent pixel reads as blocked (nothing known there, so nothing to drive through).
- ``npy``: a 2-D numpy array, bool or 0/1 numbers, ``True``/``1`` = blocked.
- ``npz``: a numpy archive holding a single array, or an array under the key ``"map"``.

All errors on bad files are :class:`~imipath.errors.MapFormatError` with the path and, for text
formats, the 1-based line number: ``path:line: what is wrong``.
"""

from __future__ import annotations

import logging
import os
import warnings
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imipath.errors import MapError, MapFormatError
from imipath.files import atomic_write
from imipath.grid.core import validate_grid

logger = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]

MPD_SPLITS: dict[str, str] = {"train": "arr_0", "validation": "arr_4", "test": "arr_8"}
"""MP dataset split name -> the ``.npz`` key holding its maps ``(N, H, W)``, ``1 = free``."""

_INVALID = 2
"""Lookup-table value of a character that is not a cell."""


def _lut(free: str, blocked: str) -> np.ndarray:
    """Character table for code points 0..127: 0 free, 1 blocked, :data:`_INVALID` otherwise."""
    table = np.full(128, _INVALID, dtype=np.uint8)
    table[[ord(ch) for ch in free]] = 0
    table[[ord(ch) for ch in blocked]] = 1
    return table


_ASCII_LUT = _lut(free=".", blocked="#@")
_MOVINGAI_LUT = _lut(free=".GS", blocked="@OTW")


# --------------------------------------------------------------------------------------------
# Shared text helpers
# --------------------------------------------------------------------------------------------


def _read_text(path: Path) -> str:
    """The file's text with a UTF-8 BOM removed; a binary file is a :class:`MapFormatError`."""
    try:
        return path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise MapFormatError(
            f"{path}: not a text file (byte {err.start} is not UTF-8); "
            f"supported formats: {', '.join(FORMATS)}"
        ) from None


def _numbered_lines(text: str) -> list[tuple[int, str]]:
    """``(line_number, line)`` pairs, 1-based, with CR and trailing whitespace removed."""
    return [(i, line.rstrip()) for i, line in enumerate(text.split("\n"), start=1)]


def _trim_blank(lines: list[tuple[int, str]]) -> list[tuple[int, str]]:
    """Drop blank lines at the start and at the end."""
    lo, hi = 0, len(lines)
    while lo < hi and not lines[lo][1]:
        lo += 1
    while hi > lo and not lines[hi - 1][1]:
        hi -= 1
    return lines[lo:hi]


def _check_widths(rows: list[tuple[int, str]], source: str, width: int | None = None) -> int:
    """Check that every row has the same length (or ``width`` when given); return it."""
    expected = len(rows[0][1]) if width is None else width
    for line_no, row in rows:
        if len(row) != expected:
            why = "the header's width" if width is not None else f"line {rows[0][0]}"
            raise MapFormatError(
                f"{source}:{line_no}: row has {len(row)} cells, expected {expected} "
                f"(as {why}); every row of a map must have the same width"
            )
    return expected


def _rows_to_grid(
    rows: list[tuple[int, str]],
    table: np.ndarray,
    source: str,
    what: str,
    width: int | None = None,
) -> np.ndarray:
    """Turn character rows into a bool grid through a lookup ``table``: an unknown character
    (a NUL byte, say) is named first, then rows of unequal width (or not ``width`` wide)."""
    codes = np.frombuffer("".join(row for _, row in rows).encode("utf-32-le"), dtype="<u4")
    values = np.where(codes < 128, table[np.minimum(codes, 127)], _INVALID)
    bad = np.flatnonzero(values == _INVALID)
    if bad.size:
        ends = np.cumsum([len(row) for _, row in rows])
        r = int(np.searchsorted(ends, bad[0], side="right"))
        line_no, row = rows[r]
        c = int(bad[0]) - (int(ends[r - 1]) if r else 0)
        raise MapFormatError(
            f"{source}:{line_no}: unknown character {row[c]!r} in column {c + 1}; {what}"
        )
    width = _check_widths(rows, source, width)
    return np.ascontiguousarray(values.reshape(len(rows), width).astype(np.bool_))


# --------------------------------------------------------------------------------------------
# ASCII
# --------------------------------------------------------------------------------------------


def parse_ascii(text: str, *, source: str = "<string>") -> np.ndarray:
    """Parse an ASCII map: one line per row, ``.`` free, ``#`` or ``@`` blocked.

    Blank lines before the first row and after the last are ignored, as is trailing whitespace,
    and a common indentation is removed, so maps can sit in indented triple-quoted strings.

    Args:
        text: the map text.
        source: name used in error messages (a path, or ``"<string>"``).

    Returns:
        Bool grid ``(H, W)``, ``True`` = blocked.

    Raises:
        MapFormatError: no rows, ragged rows, or an unknown character (naming the line).
    """
    rows = _trim_blank(_numbered_lines(text))
    if not rows:
        raise MapFormatError(f"{source}: empty map; expected rows of '.' (free) and '#' (blocked)")
    indent = min(len(row) - len(row.lstrip()) for _, row in rows if row)
    rows = [(n, row[indent:]) for n, row in rows]
    return _rows_to_grid(
        rows, _ASCII_LUT, source, "ASCII maps use '.' (free) and '#' or '@' (blocked)"
    )


def to_ascii(grid: np.ndarray) -> str:
    """Render a grid as ASCII rows (``.`` free, ``#`` blocked) joined by newlines, no final one."""
    grid = validate_grid(grid)
    chars = np.where(grid, "#", ".")
    return "\n".join("".join(row) for row in chars)


def read_ascii(path: PathLike) -> np.ndarray:
    """Read an ASCII map file (see :func:`parse_ascii`)."""
    path = _existing(path)
    return parse_ascii(_read_text(path), source=str(path))


# --------------------------------------------------------------------------------------------
# MovingAI .map
# --------------------------------------------------------------------------------------------


def _parse_movingai_header(lines: list[tuple[int, str]], source: str) -> tuple[int, int, int]:
    """Read the header up to the ``map`` line; return ``(height, width, index of first row)``."""
    fields: dict[str, str] = {}
    for i, (line_no, line) in enumerate(lines):
        if not line:
            continue
        key, _, value = line.strip().partition(" ")
        key, value = key.lower(), value.strip()
        if key == "map" and not value:
            return _movingai_size(fields, source, line_no) + (i + 1,)
        if key not in ("type", "height", "width") or not value:
            raise MapFormatError(
                f"{source}:{line_no}: malformed MovingAI header line {line!r}; expected "
                "'type octile', 'height H', 'width W', then 'map'"
            )
        if key in fields:
            raise MapFormatError(f"{source}:{line_no}: header field {key!r} given twice")
        fields[key] = value
    raise MapFormatError(
        f"{source}: MovingAI header has no 'map' line; expected 'type octile', 'height H', "
        "'width W', then 'map' and the rows"
    )


def _movingai_size(fields: dict[str, str], source: str, line_no: int) -> tuple[int, int]:
    missing = [k for k in ("type", "height", "width") if k not in fields]
    if missing:
        raise MapFormatError(
            f"{source}:{line_no}: MovingAI header lacks {', '.join(missing)} before 'map'"
        )
    if fields["type"].lower() != "octile":
        raise MapFormatError(
            f"{source}: map type {fields['type']!r} is not supported; only 'type octile' is"
        )
    size = []
    for key in ("height", "width"):
        try:
            value = int(fields[key])
        except ValueError:
            value = 0
        if value <= 0:
            raise MapFormatError(
                f"{source}: header {key} {fields[key]!r} is not a positive integer"
            )
        size.append(value)
    return size[0], size[1]


def parse_movingai_map(text: str, *, source: str = "<string>") -> np.ndarray:
    """Parse the text of a MovingAI ``.map`` file.

    Args:
        text: the file's text (LF or CRLF line ends).
        source: name used in error messages.

    Returns:
        Bool grid ``(height, width)``, ``True`` = blocked (``@ O T W``), free = ``. G S``.

    Raises:
        MapFormatError: malformed header, wrong number of rows, wrong row width, or an unknown
            terrain letter, naming the line.
    """
    lines = _numbered_lines(text)
    height, width, first = _parse_movingai_header(lines, source)
    rows = lines[first:]
    while rows and not rows[-1][1]:
        rows.pop()
    if len(rows) != height:
        where = rows[height][0] if len(rows) > height else lines[first - 1][0] + len(rows)
        raise MapFormatError(
            f"{source}:{where}: expected {height} rows after 'map' (the header's height), "
            f"found {len(rows)}"
        )
    return _rows_to_grid(
        rows,
        _MOVINGAI_LUT,
        source,
        "MovingAI terrain is '.' 'G' 'S' (free), '@' 'O' 'T' 'W' (blocked)",
        width,
    )


def read_movingai_map(path: PathLike) -> np.ndarray:
    """Read a MovingAI ``.map`` file (see :func:`parse_movingai_map`)."""
    path = _existing(path)
    return parse_movingai_map(_read_text(path), source=str(path))


# --------------------------------------------------------------------------------------------
# The ImiPath authors' 0/1 text maps
# --------------------------------------------------------------------------------------------


def parse_imipath_txt(text: str, *, source: str = "<string>") -> np.ndarray:
    """Parse the ImiPath authors' text map: rows of space-separated ``1`` (free) / ``0`` (obstacle).

    Returns:
        Bool grid ``(H, W)``, ``True`` = blocked (the file's ``0``).

    Raises:
        MapFormatError: no rows, ragged rows, or a token other than ``0``/``1``.
    """
    rows = _trim_blank(_numbered_lines(text))
    if not rows:
        raise MapFormatError(f"{source}: empty map; expected rows of space-separated 1/0")
    cells = [(n, "".join(_binary_tokens(line, n, source))) for n, line in rows]
    _check_widths(cells, source)
    chars = np.array([list(row) for _, row in cells])
    return np.ascontiguousarray(chars == "0")


def _binary_tokens(line: str, line_no: int, source: str) -> list[str]:
    tokens = line.split()
    for col, token in enumerate(tokens, start=1):
        if token not in ("0", "1"):
            raise MapFormatError(
                f"{source}:{line_no}: token {token!r} in column {col} is not 0 or 1; "
                "ImiPath text maps hold space-separated 1 (free) and 0 (obstacle)"
            )
    return tokens


def read_imipath_txt(path: PathLike) -> np.ndarray:
    """Read one of the ImiPath authors' text maps (see :func:`parse_imipath_txt`)."""
    path = _existing(path)
    return parse_imipath_txt(_read_text(path), source=str(path))


def _first_line(path: Path) -> str:
    """The first non-blank line of a text file, stripped."""
    return next((line.strip() for line in _read_text(path).split("\n") if line.strip()), "")


def _is_movingai_text(path: Path) -> bool:
    """A MovingAI header (``type ...``) on the first line."""
    return _first_line(path).lower().startswith("type ")


def _is_imipath_text(path: Path) -> bool:
    """A first line of 0/1 tokens (the ImiPath authors' maps)."""
    first = _first_line(path)
    return bool(first) and set(first) <= set("01 \t")


# --------------------------------------------------------------------------------------------
# numpy and the MP dataset
# --------------------------------------------------------------------------------------------


def _as_grid(array: np.ndarray, source: str) -> np.ndarray:
    """:func:`validate_grid`, with the file named in the error."""
    try:
        return validate_grid(array)
    except MapFormatError:
        raise
    except MapError as err:
        raise MapFormatError(f"{source}: {err}") from None


def _open_npz(path: Path) -> np.lib.npyio.NpzFile:
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise MapFormatError(f"{path}: cannot read as numpy archive ({err})") from None


def _npz_array(archive: np.lib.npyio.NpzFile, key: str, path: Path) -> np.ndarray:
    """``archive[key]``; an array that cannot be read without pickle is a format error."""
    try:
        return np.asarray(archive[key])
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise MapFormatError(f"{path}[{key}]: cannot read the array ({err})") from None


def _is_mpd_file(path: Path) -> bool:
    """An ``.npz`` archive with the MP dataset's split keys."""
    with _open_npz(path) as archive:
        return _is_mpd(archive.files)


def _is_mpd(keys: Sequence[str]) -> bool:
    return set(MPD_SPLITS.values()) <= set(keys)


NPY_MAGIC = b"\x93NUMPY"
"""The first bytes of every ``.npy`` file."""


def read_npy(path: PathLike) -> np.ndarray:
    """Read a ``.npy`` map: a 2-D bool or 0/1 array, ``True``/``1`` = blocked.

    Raises:
        MapFormatError: unreadable file, not 2-D, or values other than 0/1.
    """
    path = _existing(path)
    with open(path, "rb") as fh:
        magic = fh.read(len(NPY_MAGIC))
    if magic != NPY_MAGIC:
        raise MapFormatError(f"{path}: not a .npy file (no numpy header); check --format")
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as err:
        raise MapFormatError(f"{path}: cannot read as .npy ({err})") from None
    return _as_grid(array, str(path))


def read_npz(path: PathLike) -> np.ndarray:
    """Read a ``.npz`` map holding a single array, or an array under the key ``"map"``.

    Raises:
        MapFormatError: several arrays and none named ``"map"``, or the array is not a valid grid.
    """
    path = _existing(path)
    with _open_npz(path) as archive:
        keys = list(archive.files)
        if "map" in keys:
            key = "map"
        elif len(keys) == 1:
            key = keys[0]
        else:
            hint = "; it looks like the MP dataset: use format='mpd'" if _is_mpd(keys) else ""
            raise MapFormatError(
                f"{path}: archive holds {len(keys)} arrays ({', '.join(keys[:6])}"
                f"{', ...' if len(keys) > 6 else ''}) and none named 'map'{hint}"
            )
        return _as_grid(_npz_array(archive, key, path), f"{path}[{key}]")


def read_mpd_split(path: PathLike, split: str = "test") -> np.ndarray:
    """All maps of one split of an MP dataset ``.npz``.

    Args:
        path: the ``.npz`` file (keys ``arr_0`` .. ``arr_11``).
        split: ``"train"`` (``arr_0``), ``"validation"`` (``arr_4``) or ``"test"`` (``arr_8``).

    Returns:
        Bool array ``(N, H, W)``, ``True`` = blocked (the file stores ``1 = free``).

    Raises:
        MapFormatError: unknown split, missing key, wrong shape, or non-binary values.
    """
    key = _mpd_key(split)
    path = _existing(path)
    with _open_npz(path) as archive:
        if key not in archive.files:
            raise MapFormatError(
                f"{path}: no array {key!r} (the {split} split); an MP dataset archive holds "
                f"{', '.join(MPD_SPLITS.values())}"
            )
        maps = _npz_array(archive, key, path)
    if maps.ndim != 3 or 0 in maps.shape:
        raise MapFormatError(f"{path}[{key}]: expected maps (N, H, W), got shape {maps.shape}")
    if not np.isin(maps, (0, 1)).all():
        raise MapFormatError(f"{path}[{key}]: maps must hold only 0 (obstacle) and 1 (free)")
    return np.ascontiguousarray(maps == 0)


def read_mpd_npz(path: PathLike, *, split: str = "test", index: int = 0) -> np.ndarray:
    """One map of an MP dataset ``.npz`` (see :func:`read_mpd_split`).

    Returns:
        Bool grid ``(H, W)``, ``True`` = blocked.

    Raises:
        MapFormatError: unknown split, or ``index`` outside ``0 .. N-1`` (the message says N).
    """
    maps = read_mpd_split(path, split)
    n = maps.shape[0]
    if isinstance(index, bool) or not isinstance(index, int | np.integer) or not 0 <= index < n:
        raise MapFormatError(
            f"{path}: map index {index!r} is out of range for the {split} split; "
            f"valid indices are 0..{n - 1}"
        )
    return np.ascontiguousarray(maps[int(index)])


def _mpd_key(split: str) -> str:
    try:
        return MPD_SPLITS[split]
    except (KeyError, TypeError):
        raise MapFormatError(
            f"unknown split {split!r}; choose one of {', '.join(MPD_SPLITS)}"
        ) from None


# --------------------------------------------------------------------------------------------
# Images
# --------------------------------------------------------------------------------------------

MAX_IMAGE_PIXELS = 4096 * 4096
"""Largest image map read, in pixels (checked from the header, before decoding)."""


def read_png(path: PathLike, *, threshold: int = 128) -> np.ndarray:
    """Read an image map with Pillow; a pixel is free when its grey level is ``>= threshold``.

    Grey levels: greyscale images as stored (16-bit images scaled to 0..255); colour images by
    ITU-R 601 luminance ``0.299 R + 0.587 G + 0.114 B``. With an alpha channel the grey level is
    multiplied by ``alpha / 255`` (composited over black), so transparent pixels are blocked.

    Args:
        path: the image file (PNG, or anything Pillow opens).
        threshold: grey level from which a pixel is free, an integer in ``1..255``.

    Returns:
        Bool grid ``(height, width)`` of the image, ``True`` = blocked.

    Raises:
        MapFormatError: bad threshold, unreadable image, or an unsupported pixel mode.
    """
    if isinstance(threshold, bool) or not isinstance(threshold, int | np.integer):
        raise MapFormatError(f"threshold must be an integer in 1..255, got {threshold!r}")
    if not 1 <= threshold <= 255:
        raise MapFormatError(f"threshold must be in 1..255, got {threshold}")
    path = _existing(path)
    level, scale = _grey_levels(path)
    return np.ascontiguousarray(level < int(threshold) * scale)


def _grey_levels(path: Path) -> tuple[np.ndarray, int]:
    """Grey levels as exact integers: ``(level (H, W) int64, scale)``, grey = ``level / scale``.

    Integer arithmetic keeps the threshold exact (a grey 128 pixel is free at threshold 128).
    """
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(path)
    except Image.DecompressionBombError:
        raise MapFormatError(
            f"{path}: the image is larger than {MAX_IMAGE_PIXELS} pixels, the image map limit"
        ) from None
    except (OSError, ValueError, EOFError, SyntaxError) as err:
        raise MapFormatError(f"{path}: cannot read as an image ({err})") from None
    try:
        with image:
            width, height = image.size
            if width * height > MAX_IMAGE_PIXELS:
                raise MapFormatError(
                    f"{path}: the image is {width}x{height} pixels, more than the "
                    f"{MAX_IMAGE_PIXELS} pixels an image map may have"
                )
            image.load()
            mode = image.mode
            if mode in ("I;16", "I;16L", "I;16B"):
                return np.asarray(image, dtype=np.int64), 257
            if mode not in ("1", "L", "LA", "RGB", "RGBA", "P", "PA"):
                raise MapFormatError(
                    f"{path}: image mode {mode!r} is not supported; save it as 8-bit grey or RGB(A)"
                )
            has_alpha = mode in ("LA", "RGBA", "PA") or "transparency" in image.info
            rgba = np.asarray(image.convert("RGBA"), dtype=np.int64)
    except MapFormatError:
        raise
    except (OSError, ValueError, EOFError, SyntaxError, Image.DecompressionBombError) as err:
        raise MapFormatError(f"{path}: cannot read as an image ({err})") from None
    # ITU-R 601 luminance in thousandths: 0.299 R + 0.587 G + 0.114 B
    level = rgba[..., 0] * 299 + rgba[..., 1] * 587 + rgba[..., 2] * 114
    if has_alpha:
        return level * rgba[..., 3], 1000 * 255
    return level, 1000


# --------------------------------------------------------------------------------------------
# Writers
# --------------------------------------------------------------------------------------------


def _write_text(path: PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (LF line ends, ASCII)."""
    with atomic_write(path, "w", encoding="ascii", newline="\n") as handle:
        handle.write(text)
    logger.debug("wrote %s", path)
    return Path(path)


def write_ascii(path: PathLike, grid: np.ndarray) -> Path:
    """Write ``grid`` as an ASCII map (``.`` free, ``#`` blocked), atomically.

    Returns:
        The path written.
    """
    return _write_text(path, to_ascii(grid) + "\n")


def write_movingai_map(path: PathLike, grid: np.ndarray) -> Path:
    """Write ``grid`` as a MovingAI ``.map`` (``.`` free, ``@`` blocked), atomically.

    Returns:
        The path written.
    """
    grid = validate_grid(grid)
    h, w = grid.shape
    rows = "\n".join("".join(row) for row in np.where(grid, "@", "."))
    return _write_text(path, f"type octile\nheight {h}\nwidth {w}\nmap\n{rows}\n")


# --------------------------------------------------------------------------------------------
# The front door
# --------------------------------------------------------------------------------------------


def _existing(path: PathLike) -> Path:
    p = Path(path)
    if not p.exists():
        raise MapFormatError(f"no such file: {p}")
    if not p.is_file():
        raise MapFormatError(f"not a file: {p}")
    return p


@dataclass(frozen=True, kw_only=True)
class MapFormat:
    """One map file format: how it is read, written and recognised.

    Attributes:
        name: the format's key (``format=NAME``, ``--format NAME``).
        description: one line for help texts and error messages.
        extensions: the file extensions it reads, lower case with the dot. Formats that share
            an extension are told apart by their ``sniff``, in registration order; one without
            ``sniff`` takes the files no other claims.
        read: ``read(path, **options) -> (H, W) bool``, True = blocked.
        options: the reader options of :func:`load_map` that ``read`` takes.
        write: ``write(path, grid) -> path``, or None for a format that is only read.
        sniff: ``sniff(path) -> bool``, whether a file of a shared extension is in this format.
    """

    name: str
    description: str
    extensions: tuple[str, ...]
    read: Callable[..., np.ndarray]
    options: tuple[str, ...] = ()
    write: Callable[[PathLike, np.ndarray], Path] | None = None
    sniff: Callable[[Path], bool] | None = None


FORMATS: dict[str, MapFormat] = {}
"""Every map format by name, in registration order."""


def register_format(fmt: MapFormat) -> None:
    """Add (or replace) a map format; :func:`load_map`, :func:`save_map` and the CLI read it."""
    FORMATS[fmt.name] = fmt


def map_help() -> str:
    """One line per format for a ``--map`` or ``--format`` help text: name, extensions, what."""
    return "; ".join(
        f"{f.name} ({' '.join(f.extensions)}): {f.description}" for f in FORMATS.values()
    )


def _unknown_format(name: str) -> MapFormatError:
    return MapFormatError(f"unknown map format {name!r}; supported formats: {', '.join(FORMATS)}")


def detect_format(path: PathLike) -> str:
    """The format :func:`load_map` would use for ``path`` (a key of :data:`FORMATS`).

    The extension picks the candidates; when several share it, their sniffers decide (``.txt``:
    a ``type`` header is MovingAI, rows of 0/1 are the ImiPath authors' maps, anything else
    ASCII; ``.npz`` holding ``arr_0``, ``arr_4`` and ``arr_8`` is the MP dataset).

    Raises:
        MapFormatError: missing file or unknown extension (listing the supported formats).
    """
    p = _existing(path)
    found = [f for f in FORMATS.values() if p.suffix.lower() in f.extensions]
    if not found:
        known = dict.fromkeys(e for f in FORMATS.values() for e in f.extensions)
        raise MapFormatError(
            f"{p}: unknown map extension {p.suffix or '(none)'!r}; known extensions: "
            f"{', '.join(known)}; or pass format= one of: {', '.join(FORMATS)}"
        )
    if len(found) == 1:
        return found[0].name
    for fmt in found:
        if fmt.sniff is not None and fmt.sniff(p):
            return fmt.name
    rest = [f for f in found if f.sniff is None]
    if not rest:
        raise MapFormatError(
            f"{p}: cannot tell its format; pass format= one of: {', '.join(FORMATS)}"
        )
    return rest[0].name


def load_map(
    path: PathLike,
    *,
    format: str | None = None,
    split: str = "test",
    index: int = 0,
    threshold: int = 128,
) -> np.ndarray:
    """Load a map from any registered format.

    Args:
        path: the map file.
        format: a key of :data:`FORMATS`; ``None`` picks it from the extension and content
            (see :func:`detect_format`).
        split: MP dataset split (``"train"``, ``"validation"``, ``"test"``); ``mpd`` only.
        index: which map of the split, ``0 .. N-1``; ``mpd`` only.
        threshold: grey level from which a pixel is free, ``1..255``; ``png`` only.

    Returns:
        Bool grid ``(H, W)``, ``True`` = blocked.

    Raises:
        MapFormatError: missing file, unknown extension or format name, or a malformed file.
    """
    name = detect_format(path) if format is None else format
    fmt = FORMATS.get(name)
    if fmt is None:
        raise _unknown_format(name)
    given = {"split": split, "index": index, "threshold": threshold}
    grid = fmt.read(path, **{k: given[k] for k in fmt.options})
    logger.debug("loaded %s as %s: shape %s", path, name, grid.shape)
    return grid


def save_map(path: PathLike, grid: np.ndarray, *, format: str | None = None) -> Path:
    """Write ``grid`` ``(H, W)`` bool in ``format`` (default: the first writable format of the
    path's extension), atomically; the path written.

    Raises:
        MapFormatError: an unknown format, one that is only read, or no writer for the extension.
    """
    suffix = Path(path).suffix.lower()
    if format is None:
        writers = [f for f in FORMATS.values() if suffix in f.extensions and f.write is not None]
        if not writers:
            raise MapFormatError(f"{path}: no map format writes {suffix or '(none)'!r} files")
        fmt = writers[0]
    elif format not in FORMATS:
        raise _unknown_format(format)
    else:
        fmt = FORMATS[format]
    if fmt.write is None:
        raise MapFormatError(f"map format {fmt.name!r} is read only")
    return fmt.write(path, grid)


for _fmt in (
    MapFormat(
        name="ascii", description="text grid, '.' free, '#' or '@' blocked",
        extensions=(".txt", ".ascii"), read=read_ascii, write=write_ascii,
    ),
    MapFormat(
        name="movingai",
        description="MovingAI map ('type octile' header); '.' 'G' 'S' free, '@' 'O' 'T' 'W' "
        "blocked",
        extensions=(".map", ".txt"), read=read_movingai_map, write=write_movingai_map,
        sniff=_is_movingai_text,
    ),
    MapFormat(
        name="imipath",
        description="ImiPath authors' text maps: rows of space-separated 1/0, 1 = free",
        extensions=(".txt",), read=read_imipath_txt, sniff=_is_imipath_text,
    ),
    MapFormat(
        name="mpd", description="MP dataset (arr_0 train, arr_4 validation, arr_8 test; 1 = free); "
        "pick a map with split and index",
        extensions=(".npz",), read=read_mpd_npz, options=("split", "index"), sniff=_is_mpd_file,
    ),
    MapFormat(
        name="png", description="image, pixel >= threshold is free; RGBA: luminance over black, "
        "transparent = blocked",
        extensions=(".png",), read=read_png, options=("threshold",),
    ),
    MapFormat(
        name="npy", description="2-D array, bool or 0/1, 1 = blocked", extensions=(".npy",),
        read=read_npy,
    ),
    MapFormat(
        name="npz", description="a single array or an array named 'map', 1 = blocked",
        extensions=(".npz",), read=read_npz,
    ),
):  # fmt: skip
    register_format(_fmt)


__all__ = [
    "FORMATS",
    "MAX_IMAGE_PIXELS",
    "MPD_SPLITS",
    "MapFormat",
    "detect_format",
    "load_map",
    "map_help",
    "parse_ascii",
    "parse_imipath_txt",
    "parse_movingai_map",
    "read_ascii",
    "read_imipath_txt",
    "read_movingai_map",
    "read_mpd_npz",
    "read_mpd_split",
    "read_npy",
    "read_npz",
    "read_png",
    "register_format",
    "save_map",
    "to_ascii",
    "write_ascii",
    "write_movingai_map",
]
