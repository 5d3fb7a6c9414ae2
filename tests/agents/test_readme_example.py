"""The README's plug-in example runs as written."""

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_readme_player_example_runs(tmp_path):
    text = (ROOT / "README.md").read_text()
    section = text.split("<!-- section:agents -->")[1].split("<!-- /section:agents -->")[0]
    player, loop = re.findall(r"```python\n(.*?)```", section, re.S)
    (tmp_path / "my_player.py").write_text(player)
    (tmp_path / "game.py").write_text(loop)
    r = subprocess.run([sys.executable, "game.py"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env={**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}"})
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("winner:")
