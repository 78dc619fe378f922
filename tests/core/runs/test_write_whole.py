"""core/runs/frame.py write_whole: a file written whole or not at all, one error otherwise."""

from __future__ import annotations

import pytest
from diffobs.core.errors import InputFileError
from diffobs.core.runs.frame import write_whole


def test_text_and_bytes_are_written_whole_with_no_part_left(tmp_path):
    out = tmp_path / "deep" / "page.html"
    assert write_whole(out, "héllo\n") == out
    assert out.read_bytes() == "héllo\n".encode()
    write_whole(out, b"\x00\x01")  # replaces the file
    assert out.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in out.parent.iterdir()) == ["page.html"]


def test_a_path_that_cannot_be_a_file_is_one_input_error():
    """/dev/null is a file, so nothing can be made under it: exit 2, naming the path."""
    with pytest.raises(InputFileError) as raised:
        write_whole("/dev/null/x.html", "text")
    assert raised.value.exit_code == 2
    assert str(raised.value).startswith("/dev/null/x.html: cannot write here: ")
