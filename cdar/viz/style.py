"""The style of every result figure: one colour and marker per planner, a colour per overlap ratio,
fonts and sizes for screen and for an IEEE two-column paper.

A planner keeps its colour and marker in every figure (line, band and marker alike), so a reader
who learnt that MCHS is the blue circle in one figure reads the next one without its legend. The
colours are Okabe and Ito's colour-blind-safe palette. A planner *mode* named ``"<planner> ..."``
(``"fchs anytime"``, ``"fchs W=1.1"``) keeps its planner's colour and takes a marker and a line
style of its own. An overlap ratio rho in [0, 1] has a fixed colour of the ``viridis`` map, so
rho = 0.5 looks the same in every Fig. 9. Other groupings (say one line per n) take colours of a
sequential map over the values shown.

Figures are laid out at the width of an IEEE column (:data:`SINGLE_COLUMN`, 3.5 in) or of the
page (:data:`DOUBLE_COLUMN`, 7.16 in) and drawn with the fonts of :data:`RC` (7 to 8 pt at that
size), so a PNG at :data:`SCREEN_DPI` is about 1400 px wide and a PDF drops into a paper as is.

>>> planner_style("mchs")["color"], planner_style("mchs")["marker"]
('#0072B2', 'o')
>>> planner_style("fchs anytime")["color"] == planner_style("fchs")["color"]
True
>>> rho_color(0.5) == rho_color(0.5) != rho_color(0.8)
True
"""

from __future__ import annotations

import zlib
from typing import Any, Sequence

from matplotlib import colormaps
from matplotlib.colors import to_hex

#: Inches: the width of one column and of the whole text block of an IEEE two-column paper.
SINGLE_COLUMN = 3.5
DOUBLE_COLUMN = 7.16
#: Pixels per inch of the PNGs: a page-wide figure is about 1400 px wide.
SCREEN_DPI = 200
#: The smallest font, in points at print size, that any text of a result figure may have.
MIN_FONT_PT = 7.0

#: Matplotlib settings of every result figure (used as ``matplotlib.rc_context(RC)``).
RC: dict[str, Any] = {
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 7.0,
    "legend.title_fontsize": 7.0,
    "figure.titlesize": 8.0,
    "lines.linewidth": 1.2,
    "lines.markersize": 4.0,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "pdf.fonttype": 42,  # TrueType fonts embedded: what IEEE's PDF checks accept, and text stays text
    "savefig.bbox": None,
}

#: planner -> display name (the paper's names), colour and marker.
PLANNER_STYLES: dict[str, dict[str, str]] = {
    "mchs": {"label": "MCHS", "color": "#0072B2", "marker": "o"},
    "fchs": {"label": "FCHS", "color": "#D55E00", "marker": "s"},
    "split": {"label": "Single-MCHS-Split", "color": "#009E73", "marker": "^"},
    "greedy": {"label": "Greedy", "color": "#E69F00", "marker": "v"},
    "single": {"label": "Single-arm MCHS", "color": "#CC79A7", "marker": "D"},
}
#: A planner this table does not know: grey, so it never takes a known planner's colour.
OTHER_STYLE = {"color": "#555555", "marker": "x"}
#: Marker and line style of the planner modes the benchmarks run (with the planner's colour).
MODE_STYLES = {
    "anytime": ("X", ":"),
    "W=1.1": ("P", "--"),
    "W=1.25": ("*", "--"),
    "W=1.5": ("h", "-."),
    "W=2": ("<", "-."),
}
_OTHER_MODE_MARKERS = (">", "d", "p", "H")


def planner_style(name: str) -> dict[str, str]:
    """Label, colour, marker and line style of a planner, or of a planner's mode ``"<planner> <mode>"``.

    A mode keeps its planner's colour and takes its marker and line style from :data:`MODE_STYLES`
    (another mode: a marker chosen by a checksum of its text, dash-dotted), so one mode has one
    style in every figure. The mode ``exact`` keeps the planner's own style.

    >>> planner_style("greedy")
    {'label': 'Greedy', 'color': '#E69F00', 'marker': 'v', 'linestyle': '-'}
    >>> s = planner_style("fchs W=1.1"); (s["label"], s["linestyle"])
    ('FCHS W=1.1', '--')
    >>> planner_style("nobody")["color"]
    '#555555'
    """
    base, _, mode = str(name).partition(" ")
    style = PLANNER_STYLES.get(base)
    if style is None:
        return {"label": str(name), **OTHER_STYLE, "linestyle": "-"}
    if not mode or mode == "exact":
        return {**style, "label": style["label"] + (" exact" if mode else ""), "linestyle": "-"}
    marker, line = MODE_STYLES.get(mode, (_OTHER_MODE_MARKERS[zlib.crc32(mode.encode()) % 4], "-."))
    return {"label": f"{style['label']} {mode}", "color": style["color"], "marker": marker, "linestyle": line}


def rho_color(rho: float) -> str:
    """The colour of overlap ratio ``rho`` (0 to 1) in every figure: ``viridis`` at 0.9 rho.

    0.9: the map's last tenth is a yellow that does not show on white.
    """
    return to_hex(colormaps["viridis"](0.9 * min(max(float(rho), 0.0), 1.0)))


def hue_styles(hue: str, values: Sequence[Any]) -> dict[Any, dict[str, str]]:
    """One style (label, colour, marker, line style) per value of the column ``hue``.

    ``planner`` (or ``mode``) values take :func:`planner_style`, in the order of
    :data:`PLANNER_STYLES`; ``rho`` values :func:`rho_color` with circles; any other column takes
    a sequential map over the sorted values shown. The mapping's order is the legend's.

    >>> hue_styles("rho", [0.2, 0.8])[0.2]["label"]
    'rho = 0.2'
    >>> len(set(s["color"] for s in hue_styles("n", [10, 20, 30]).values()))
    3
    """
    if hue in ("planner", "mode"):  # in the order of PLANNER_STYLES, a planner's modes together
        order = list(PLANNER_STYLES)
        rank = {  # a planner's exact mode first, then its other modes by name
            v: (
                order.index(str(v).split(" ")[0]) if str(v).split(" ")[0] in order else len(order),
                str(v).partition(" ")[2] not in ("", "exact"),
                str(v),
            )
            for v in values
        }
        return {v: planner_style(v) for v in sorted(values, key=rank.__getitem__)}
    if hue == "rho":
        return {
            v: {"label": f"rho = {v:g}", "color": rho_color(v), "marker": "o", "linestyle": "-"} for v in sorted(values)
        }
    ordered = sorted(values)
    cmap = colormaps["plasma"]
    span = max(len(ordered) - 1, 1)
    return {
        v: {
            "label": f"{hue} = {v:g}" if isinstance(v, (int, float)) else f"{hue} = {v}",
            "color": to_hex(cmap(0.85 * i / span)),
            "marker": "o",
            "linestyle": "-",
        }
        for i, v in enumerate(ordered)
    }
