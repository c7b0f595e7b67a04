"""The README's Python example runs as written (matplotlib replaced by a recorder: it is the
example's dependency, not the package's) and plots a bell-shaped hand speed."""

import sys
import types

import numpy as np


def test_readme_example(root, monkeypatch, capsys):
    text = (root / "README.md").read_text()
    block = text.split("\n## Python\n", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    plotted = {}
    pyplot = types.ModuleType("matplotlib.pyplot")
    pyplot.plot = lambda x, y: plotted.setdefault("speed", (np.asarray(x), np.asarray(y)))
    pyplot.xlabel = pyplot.ylabel = lambda label: None
    pyplot.savefig = lambda path: plotted.setdefault("file", path)
    matplotlib = types.ModuleType("matplotlib")
    matplotlib.pyplot = pyplot
    monkeypatch.setitem(sys.modules, "matplotlib", matplotlib)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", pyplot)
    monkeypatch.chdir(root)  # the example's paths are the repository's
    exec(compile(block, "README.md", "exec"), {"__name__": "readme"})
    assert "'reached': array(True)" in capsys.readouterr().out
    t, speed = plotted["speed"]
    assert plotted["file"] == "speed.png" and len(t) == len(speed) > 100
    # A terminal gate: at rest when Γ opens and at the deadline, one peak between. Minimum-jerk
    # timing puts it at mid-gesture; the arm's changing Jacobian shifts it, not by 20 % of T.
    assert speed[0] == 0 and speed[-1] < 1e-3 * speed.max()
    assert 0.3 < t[speed.argmax()] < 0.7
    rising, falling = np.diff(speed[: speed.argmax()]), np.diff(speed[speed.argmax():])
    assert (rising >= -1e-9).all() and (falling <= 1e-9).all()
