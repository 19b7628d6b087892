"""The top-level API as a type checker sees it: the lazy names keep their real signatures."""

from __future__ import annotations

from pathlib import Path

from mypy import api


def test_lazy_top_level_names_are_typed(tmp_path: Path) -> None:
    snippet = tmp_path / "use_api.py"
    snippet.write_text(
        "import peoplepose as pp\nreveal_type(pp.open_recording)\nreveal_type(pp.make_detector)\n"
    )
    out, err, status = api.run(["--strict", str(snippet)])
    assert status == 0, out + err
    assert "-> peoplepose.io.recording.Recording" in out, out
    assert "-> peoplepose.detectors.base.Detector" in out, out
    assert "Any" not in out.replace("**params: Any", ""), out
