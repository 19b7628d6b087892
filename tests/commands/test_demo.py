"""``peoplepose demo``: where its folder cannot be made, one line naming it and exit 1."""

from __future__ import annotations

from pathlib import Path

import pytest

from peoplepose.cli import main
from peoplepose.commands.demo import demo
from peoplepose.errors import OutputError


def test_a_demo_folder_under_a_file_is_an_output_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(OutputError, match=r"file/out/inputs: cannot create the folder"):
        demo(blocker / "out", jobs=1, quiet=True)


def test_the_cli_says_so_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["demo", "--out", str(blocker / "out"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and err.count("\n") == 1
    assert f"{blocker / 'out' / 'inputs'}: cannot create the folder" in err
