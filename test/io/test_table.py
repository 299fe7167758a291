"""io.table: bounded text reads and numeric CSV tables, with errors naming file, line, column."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.io.table import TableError, read_table, read_text


def test_read_text_accepts_utf8_and_a_byte_order_mark(tmp_path):
    """UTF-8 with or without BOM reads as text; the BOM is dropped."""
    path = tmp_path / "a.csv"
    path.write_bytes("\ufefft,x\n1,2 # \u00e9\n".encode())
    assert read_text(path) == "t,x\n1,2 # \u00e9\n"


@pytest.mark.parametrize("data, needle", [
    ("t,x\n".encode("utf-16"), "binary data"),
    (b"t,x\n\x00\n", "binary data"),
    ("t,x\n# \u00e9\n".encode("latin-1"), "not UTF-8 text (byte 0xe9 at offset 6)"),
])
def test_read_text_refuses_binary_and_other_encodings(tmp_path, data, needle):
    """NUL bytes (UTF-16, gzip, ...) are binary; Latin-1 is named by its first bad byte."""
    path = tmp_path / "a.csv"
    path.write_bytes(data)
    with pytest.raises(TableError, match=f"^{path}: .*{needle.replace('(', '.').replace(')', '.')}"):
        read_text(path)


def test_read_text_stops_at_the_size_limit(tmp_path):
    """A file one byte over max_bytes is refused; one at the limit is read. /dev/zero ends too."""
    path = tmp_path / "a.csv"
    path.write_bytes(b"x" * 100)
    assert len(read_text(path, max_bytes=100)) == 100
    with pytest.raises(TableError, match="larger than the limit of 99 bytes"):
        read_text(path, max_bytes=99)
    with pytest.raises(TableError, match="binary data"):
        read_text("/dev/zero")


def test_read_text_names_unreadable_paths(tmp_path):
    """A missing file and a directory: TableError with the OS reason."""
    with pytest.raises(TableError, match="No such file"):
        read_text(tmp_path / "none.csv")
    with pytest.raises(TableError, match="Is a directory"):
        read_text(tmp_path)


def test_read_table_returns_the_numeric_columns_in_order(tmp_path):
    """Header names are stripped, blank lines skipped, ``numeric`` picks and orders columns."""
    path = tmp_path / "a.csv"
    path.write_text(" t , x ,y\r\n0,1,2\r\n\r\n1,3,4\r\n")
    header, data = read_table(path, ("t", "y"), numeric=("y", "t"))
    assert header == ["t", "x", "y"]
    np.testing.assert_array_equal(data, [[2.0, 0.0], [4.0, 1.0]])


@pytest.mark.parametrize("text, needle", [
    ("", "empty, expected a header line t,x"),
    ("t\n0\n", "missing column(s) x"),
    ("t,x,t\n0,1,2\n", "duplicate column(s) t"),
    ("t,x\n0,1\n1\n", "line 3: 1 fields, the header has 2"),
    ("t,x\n0,1\n1,abc\n", "line 3, column x: not a number: 'abc'"),
    ("t,x\n0,1\n1,nan\n", "line 3, column x: nan is not a finite number"),
    ("t,x\n0,1e309\n", "line 2, column x: 1e309 is not a finite number"),
    ("t,x\n", "0 data row(s), at least 1 needed"),
    ("t,x\n0,\"1\n", "malformed CSV"),
])
def test_read_table_errors_name_line_and_column(tmp_path, text, needle):
    """Each kind of malformed table: TableError with the path and where."""
    path = tmp_path / "a.csv"
    path.write_text(text)
    with pytest.raises(TableError) as exc:
        read_table(path, ("t", "x"))
    assert str(exc.value).startswith(f"{path}: ") and needle in str(exc.value)


def test_read_table_refuses_an_oversized_field(tmp_path):
    """A field longer than csv's limit (128 KiB) is a malformed-CSV error, not a crash."""
    path = tmp_path / "a.csv"
    path.write_text("t,x\n0," + "1" * (200 * 1024) + "\n")
    with pytest.raises(TableError, match="line 2: malformed CSV"):
        read_table(path, ("t", "x"))
