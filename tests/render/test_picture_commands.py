"""``pool-arena render`` and ``pool-arena screenshot``: the table image and a replay
page's photograph from the command line."""

from __future__ import annotations

import numpy as np
from PIL import Image

from evaluation.cli import main
from pool_marl.render.opening import table_after
from pool_marl.replay import write_replay_html

from .test_replay_browser import _browser_or_skip


def test_render_saves_the_environments_frame_after_the_break(tmp_path, capsys):
    out = tmp_path / "pics" / "table.png"
    assert main(["render", "--seed", "7", "--shots", "2", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"table: {out} after 2 shots"
    frame, state = table_after(7, shots=2)
    assert np.array_equal(np.asarray(Image.open(out)), frame) and state.shot_count == 2


def test_render_and_screenshot_refuse_bad_arguments_in_one_line(tmp_path, capsys):
    for argv in (["render", "--shots", "0", "--out", str(tmp_path / "t.png")], ["render", "--break", "1,2"],
                 ["screenshot", str(tmp_path / "missing.html"), str(tmp_path / "x.png")]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("pool-arena: ") and len(err.splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_screenshot_photographs_a_replay_page(random_record, tmp_path, capsys):
    _browser_or_skip()
    html = write_replay_html(random_record, tmp_path / "game.html")
    png = tmp_path / "shot.png"
    assert main(["screenshot", str(html), str(png), "--shot", "2", "--at", "0.5"]) == 0
    assert capsys.readouterr().out.strip() == f"screenshot: {png}"
    assert Image.open(png).size == (1480, 760)
