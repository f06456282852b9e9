"""Colours and line sizes of the studio: stroke kinds (the paper's colour code), parts, guides, outlines."""

from __future__ import annotations

from dataclasses import dataclass, field


def _kind_colours() -> dict:
    return {
        "alignment": "#1f6feb",  # blue: the skeleton (paper, "alignment annotations (blue strokes)")
        "addition": "#f0883e",  # orange
        "erosion": "#2da44e",  # green
        "edge": "#6e7781",  # grey: marks
        "background": "#afb8c1",  # light grey: marks that erase edges
    }


def _part_palette() -> tuple:
    # Okabe-Ito and Tableau hues, distinguishable with the common colour-vision deficiencies
    return (
        "#4e79a7",
        "#f28e2b",
        "#59a14f",
        "#e15759",
        "#76b7b2",
        "#edc948",
        "#b07aa1",
        "#ff9da7",
        "#9c755f",
        "#bab0ac",
    )


@dataclass(frozen=True)
class Theme:
    """What the canvases and the 3D preview draw with.

    Attributes
    ----------
    kinds : stroke kind -> CSS colour (alignment blue, addition orange, erosion green, marks grey)
    parts : the palette parts take in document order (3D preview, cylinder outlines)
    outline : colour of the reprojected silhouette of the whole mesh
    cursor_guide, focus_guide : epipolar guide lines: the row under the cursor, the row of the selected key point
    edges : colour of the detected edges drawn over the drawing
    selection : colour of the selected stroke's halo
    line_width : screen pixels of an annotation line (the selected part's lines are ``selected_width``)
    point_radius : screen pixels of a key point dot
    pick_radius : screen pixels within which a click picks a vertex or a stroke
    highlight : emissive colour added to the selected part in the 3D preview
    """

    kinds: dict = field(default_factory=_kind_colours)
    parts: tuple = field(default_factory=_part_palette)
    outline: str = "#e3008c"
    cursor_guide: str = "#d1242f"
    focus_guide: str = "#8250df"
    edges: tuple = (0, 150, 200)
    selection: str = "#ffd33d"
    line_width: float = 2.0
    selected_width: float = 3.5
    point_radius: float = 4.0
    pick_radius: float = 8.0
    highlight: str = "#5a4a00"

    def part_colour(self, index: int) -> str:
        """The colour of the ``index``-th part (the palette repeats)."""
        return self.parts[int(index) % len(self.parts)]


#: the colours and sizes the widgets use by default (pass ``theme=`` to change them)
THEME = Theme()
