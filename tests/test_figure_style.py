"""The result figures, checked on what they draw: fixed planner styles, bands that stay at or above
zero, a success panel with counts, log planning time, print sizes and fonts; and the statistics
behind their bands and the claims."""

import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.colors import to_hex
from matplotlib.text import Text

from cdar.sweeps import figures as F
from cdar.sweeps import stats as S
from cdar.viz.style import DOUBLE_COLUMN, MIN_FONT_PT, PLANNER_STYLES, SINGLE_COLUMN, planner_style, rho_color


def table(planners, ns=(10, 20), seeds=5, fail=()):
    """A sweep-like table: buffer moves 0 on most seeds and 3 on one (mean - 1 SD < 0), plan time
    spanning decades, and the (planner, n, seed) of ``fail`` failed."""
    rows = []
    for k, p in enumerate(planners):
        for n in ns:
            for s in range(seeds):
                ok = (p, n, s) not in fail
                rows.append(
                    dict(
                        planner=p,
                        n=n,
                        seed=s,
                        density=0.3,
                        overlap=0.5,
                        status="success" if ok else "failure",
                        buffer_moves=(3.0 if s == 0 else 0.0) if ok else None,
                        plan_time=10.0 ** (k - 3) * (1 + s) if ok else None,
                        mc_makespan=float(n // 2 + s) if ok else None,
                    )
                )
    return pd.DataFrame(rows)


def lines(fig, prefix="line-"):
    return [ln for ax in fig.axes for ln in ax.lines if str(ln.get_gid()).startswith(prefix)]


def bands(fig):
    return [c for ax in fig.axes for c in ax.collections if str(c.get_gid()).startswith("band-")]


def test_each_planner_has_one_colour_and_marker_in_every_figure():
    fig7, _ = F.line_figure(table(["fchs", "mchs"]), ["mc_makespan", "plan_time"])
    fig8, _ = F.line_figure(table(["greedy", "split", "mchs"]).assign(D=0.3), ["buffer_moves"], panel="D")
    fig11, _ = F.line_figure(table(["single", "mchs"]), ["mc_makespan"])
    seen = {}
    for fig in (fig7, fig8, fig11):
        for ln in lines(fig):
            planner = ln.get_gid().removeprefix("line-")
            style = (to_hex(ln.get_color()), ln.get_marker())
            assert style == (to_hex(PLANNER_STYLES[planner]["color"]), PLANNER_STYLES[planner]["marker"])
            seen.setdefault(planner, set()).add(style)
        for band in bands(fig):
            planner = band.get_gid().removeprefix("band-")
            assert to_hex(band.get_facecolor()[0], keep_alpha=False) == to_hex(PLANNER_STYLES[planner]["color"])
    assert set(seen) == set(PLANNER_STYLES) and all(len(s) == 1 for s in seen.values())
    # the legend lists the planners in one order in every figure, MCHS first
    labels = [t.get_text() for t in fig8.legends[0].get_texts()]
    assert labels[:3] == ["MCHS", "Single-MCHS-Split", "Greedy"]


def test_planner_styles_are_distinct_and_modes_keep_their_planner_colour():
    styles = [(s["color"], s["marker"]) for s in PLANNER_STYLES.values()]
    assert len({c for c, _ in styles}) == len(styles) and len({m for _, m in styles}) == len(styles)
    modes = [planner_style(f"fchs {m}") for m in ("anytime", "W=1.1", "W=1.25", "W=1.5")]
    assert {m["color"] for m in modes} == {PLANNER_STYLES["fchs"]["color"]}
    assert len({(m["marker"], m["linestyle"]) for m in modes}) == len(modes)
    assert rho_color(0.5) != rho_color(0.8) and rho_color(0.5) == rho_color(0.5)


def test_no_band_goes_below_zero_where_one_standard_deviation_would():
    df = table(["mchs", "greedy"])
    ok = df[df.status == "success"].groupby(["planner", "n"]).buffer_moves
    assert ((ok.mean() - ok.std()) < 0).all()  # the old band would have gone below zero
    fig, _ = F.line_figure(df, ["buffer_moves", "mc_makespan", "plan_time"])
    drawn = bands(fig)
    assert len(drawn) == 2 * 3
    for band in drawn:
        assert isinstance(band, PolyCollection)
        y = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
        assert np.isfinite(y).all() and y.min() >= 0


def test_every_figure_has_a_success_panel_with_the_counts_of_incomplete_points():
    df = table(["mchs", "greedy"], fail={("greedy", 20, 1), ("greedy", 20, 2), ("greedy", 20, 3)})
    fig, _ = F.line_figure(df, ["mc_makespan"])
    success = next(ax for ax in fig.axes if ax.get_ylabel() == F.LABELS["success_rate"])
    counts = [t.get_text() for t in success.texts if str(t.get_gid()).startswith("count-")]
    assert counts == ["2/5"]
    greedy = next(ln for ln in success.lines if ln.get_gid() == "line-greedy")
    assert list(greedy.get_ydata()) == [1.0, 0.4]
    # the point over 2 of 5 runs is drawn hollow in the metric panel
    hollow = lines(fig, "partial-")
    assert [(ln.get_gid(), list(ln.get_xdata())) for ln in hollow] == [("partial-greedy", [20])]


def test_a_finished_panel_counts_only_the_searches_the_budget_did_not_stop():
    # FCHS returns its best plan when the budget stops its search: a success, not a finished search.
    df = table(["mchs", "fchs"])
    df["planner.time_limit"] = 60.0
    stopped = (df.planner == "fchs") & (df.n == 20) & (df.seed < 3)
    df.loc[stopped, "plan_time"] = 60.5
    fig, missing = F.line_figure(df, ["finished_rate", "mc_makespan"])
    assert not missing
    success = next(ax for ax in fig.axes if ax.get_ylabel() == F.LABELS["success_rate"])
    finished = next(ax for ax in fig.axes if ax.get_ylabel() == F.LABELS["finished_rate"])
    assert not [t for t in success.texts if str(t.get_gid()).startswith("count-")]
    assert [t.get_text() for t in finished.texts if str(t.get_gid()).startswith("count-")] == ["2/5"]
    fchs = next(ln for ln in finished.lines if ln.get_gid() == "line-fchs")
    assert list(fchs.get_ydata()) == [1.0, 0.4]
    # Without a planning time, or a time limit, nothing tells a finished search.
    for column in ("plan_time", "planner.time_limit"):
        assert F.line_figure(df.drop(columns=[column]), ["finished_rate"])[1] == ["finished_rate"]


def test_planning_time_is_on_a_log_axis():
    fig, _ = F.line_figure(table(["mchs", "fchs"]), ["plan_time", "mc_makespan"])
    scales = {ax.get_ylabel(): ax.get_yscale() for ax in fig.axes if ax.get_ylabel()}
    assert scales[F.LABELS["plan_time"]] == "log" and scales[F.LABELS["mc_makespan"]] == "linear"


@pytest.mark.parametrize(
    "metrics, panel, width",
    [
        (["mc_makespan"], None, DOUBLE_COLUMN),
        ([], None, SINGLE_COLUMN),
        (["mc_makespan", "buffer_moves", "plan_time"], "D", DOUBLE_COLUMN),
    ],
)
def test_figures_are_a_column_wide_with_fonts_readable_in_print(tmp_path, metrics, panel, width):
    df = table(["mchs", "split", "greedy"])
    df["D"] = np.where(df.seed % 2, 0.2, 0.3)
    fig, _ = F.line_figure(df, metrics, panel=panel, title="a title", paper=True)
    w, h = fig.get_size_inches()
    assert w == pytest.approx(width) and h <= 9.5
    fig.canvas.draw()
    sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_text() and t.get_visible()]
    assert sizes and min(sizes) >= MIN_FONT_PT
    assert not fig._suptitle  # the paper's caption says it
    written = F.save(fig, tmp_path, "f.png", paper=True)
    assert (tmp_path / "f.pdf").read_bytes()[:5] == b"%PDF-" and "f.pdf" in written
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paired_and_unpaired_savings_differ_when_one_planner_fails_the_hard_instances():
    # greedy solves only the easy seeds 0-2; on the hard ones MCHS takes long
    rows = [dict(planner="mchs", n=20, seed=s, status="success", t=10.0 + 10 * (s >= 3)) for s in range(5)]
    rows += [
        dict(planner="greedy", n=20, seed=s, status="success" if s < 3 else "failure", t=20.0 if s < 3 else None)
        for s in range(5)
    ]
    c = S.compare(pd.DataFrame(rows), "t", "mchs", "greedy", by=["n"]).iloc[0]
    assert (c.pairs, c.ok_a, c.ok_b) == (3, 5, 3)
    assert c.paired_saving == pytest.approx(0.5) and c.unpaired_saving == pytest.approx(0.3)
    assert c.paired_lo == c.paired_hi == pytest.approx(0.5)  # the same saving on every pair
    again = S.compare(pd.DataFrame(rows), "t", "mchs", "greedy", by=["n"]).iloc[0]
    assert (again.unpaired_lo, again.unpaired_hi) == (c.unpaired_lo, c.unpaired_hi)  # seeded


def test_a_comparison_refuses_a_cell_of_two_table_sizes():
    df = pd.DataFrame(
        dict(
            planner=["mchs", "split"] * 2, n=10, seed=[0, 0, 1, 1], status="success", width=[0.9, 0.9, 0.6, 0.6], t=1.0
        )
    )
    with pytest.raises(S.MixedCell, match="width"):
        S.compare(df, "t", "mchs", "split", by=["n"])


def test_a_comparison_keeps_each_cell_key_of_its_own_type():
    # a text key beside a number (a timing tag and n) stays text and number, and cells sort by n as numbers
    rows = [
        dict(planner=p, tag=tag, n=n, seed=s, status="success", t=1.0 + (p == "b"))
        for p in ("a", "b")
        for tag in ("paper", "ur5e")
        for n in (5, 10)
        for s in range(2)
    ]
    c = S.compare(pd.DataFrame(rows), "t", "a", "b", by=["tag", "n"])
    assert c[["tag", "n"]].values.tolist() == [["paper", 5], ["paper", 10], ["ur5e", 5], ["ur5e", 10]]
    assert all(isinstance(v, (int, np.integer)) for v in c.n)
    assert c.paired_saving.tolist() == pytest.approx([0.5] * 4)
