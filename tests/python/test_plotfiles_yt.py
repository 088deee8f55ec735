"""yt reads the program's multi-level plotfiles as the program wrote them.

Runs small three-level decks, in 2-D and in 3-D, with the `amr` binary (path in
$AMR_BIN), then loads each final plotfile with yt and checks the levels, the boxes,
every field's extrema and a line-out against what `amr info` and `amr lineout` (the
program's own reader) report.
"""

import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yt

ROOT = Path(__file__).resolve().parents[2]
AMR = os.environ.get("AMR_BIN", str(ROOT / "target" / "release" / "amr"))


def amr(*args):
    return subprocess.run([AMR, *args], check=True, capture_output=True, text=True).stdout


# Per case: the deck, its steps, the name of its tag field, and a line along x through
# (y, z) that lies on no cell face of any level and crosses the refined region.
CASES = {
    "2d": ("amr_conservation_2d.ron", 4, "tag_density", (0.40234375,)),
    "3d": ("periodic_amr_3d.ron", 4, "tag_density", (0.80078125, 0.89453125)),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    deck, steps, tag, through = CASES[request.param]
    out = Path(tempfile.mkdtemp(prefix=f"amr-yt-{request.param}-"))
    deck = ROOT / "inputs" / "verification" / deck
    amr("run", str(deck), "--out", str(out), "--quiet", f"time.max_steps={steps}", "amr.plot_tags=true")
    plots = sorted(p for p in out.iterdir() if p.name.startswith("plt"))
    return plots[-1], tag, through


@pytest.fixture
def plotfile(case):
    return case[0]


def parse_info(text):
    """Levels (box lists) and field extrema from `amr info`."""
    levels, fields = [], {}
    in_fields = False
    for line in text.splitlines():
        if line.startswith("level "):
            levels.append([])
        elif line.startswith("    (") and levels:
            lo, hi = line.strip().split("-")
            levels[-1].append((eval(lo), eval(hi)))
        elif line.startswith("field "):
            in_fields = True
        elif in_fields and line.strip():
            name, lo, hi = line.split()
            fields[name] = (float(lo), float(hi))
    return levels, fields


def test_levels_and_boxes_match(plotfile):
    yt.set_log_level(50)
    ds = yt.load(str(plotfile))
    levels, _ = parse_info(amr("info", str(plotfile)))
    assert ds.index.max_level == len(levels) - 1
    assert len(levels) == 3
    for lev, boxes in enumerate(levels):
        grids = [g for g in ds.index.grids if g.Level == lev]
        assert len(grids) == len(boxes)
        dim = ds.dimensionality
        ours = sorted(tuple(lo[:dim]) + tuple(hi[:dim]) for lo, hi in boxes)
        theirs = sorted(
            tuple(int(v) for v in g.get_global_startindex()[:dim])
            + tuple(int(s + n - 1) for s, n in zip(g.get_global_startindex()[:dim], g.ActiveDimensions[:dim]))
            for g in grids
        )
        assert ours == theirs, f"level {lev}"


def test_field_extrema_match(case):
    plotfile, tag, _ = case
    yt.set_log_level(50)
    ds = yt.load(str(plotfile))
    _, fields = parse_info(amr("info", str(plotfile)))
    assert {"density", "pressure", "x_momentum", tag} <= set(fields)
    for name, (lo, hi) in fields.items():
        values = np.concatenate([g["boxlib", name].d.ravel() for g in ds.index.grids])
        # Tolerance: the values are the same 64-bit numbers.
        assert values.min() == pytest.approx(lo, rel=1e-15, abs=1e-300), name
        assert values.max() == pytest.approx(hi, rel=1e-15, abs=1e-300), name


def test_lineout_matches_yt_finest_data(case):
    plotfile, _, through = case
    yt.set_log_level(50)
    ds = yt.load(str(plotfile))
    coords = ",".join(str(c) for c in through)
    csv = amr("lineout", str(plotfile), "--field", "density", "--axis", "x", "--through", coords)
    rows = np.array([[float(v) for v in line.split(",")] for line in csv.splitlines()[1:]])
    # yt's 2-D datasets have a unit-thickness z axis; its ray takes (y, z).
    ray = ds.ortho_ray(0, through if len(through) == 2 else (through[0], 0.5))
    x = ray["index", "x"].d
    rho = ray["boxlib", "density"].d
    order = np.argsort(x)
    x, rho = x[order], rho[order]
    assert len(x) == len(rows)
    np.testing.assert_allclose(x, rows[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(rho, rows[:, 1])
