"""One Agg renderer for a set of figures, which lays out each text once: :func:`share_renderer`.

A set of figures of one shape and one style (the paper's ten, ``antires paper --plots``) draws the same
tick labels, legend entries and fonts again and again.  Text is about 60 % of drawing them (Agg's glyphs,
FreeType's layout, and matplotlib's measuring of each text several times a figure: the title's place, the
tick labels' boxes, the legend).  The shared renderer keeps, for the whole set:

- the size of every text (matplotlib keeps it per renderer: one renderer, one measure);
- the font's height metrics (ascent, descent, line gap), which matplotlib's ``Text._get_layout`` reads from
  the font's tables at every measure of every text (1135 times for the paper's ten figures, each a font
  lookup and two table reads): here once per font and size, through the renderer hook that matplotlib
  3.11 consults (``_get_font_height_metrics``, which its PDF and PS renderers define);
- the glyph layout of every string drawn (FreeType's ``FT2Font._layout``: 302 texts drawn, 144 different).

The last two mirror matplotlib 3.11's own code (``Text._get_layout``, ``RendererAgg.draw_text``), so they
are used with matplotlib 3.11 only (:data:`_MIRRORED`); with another version the renderer is matplotlib's
own, shared, and nothing else differs.  Either way the files are byte for byte those of a renderer per
figure (``tests/test_plots.py``).  Measured on the paper's ten figures: writing them 1.55 s -> 1.25 s of CPU
(benchmarks/README.md, ``bench_plots.py``).
"""

_MIRRORED = ((3, 11), (3, 12))
"""The matplotlib versions [from, to) whose ``Text._get_layout`` and ``RendererAgg.draw_text`` the caches
below reproduce step for step; outside them the shared renderer is matplotlib's own."""

_RENDERER = []


def _mirrors_matplotlib():
    import matplotlib

    lo, hi = _MIRRORED
    return lo <= tuple(matplotlib.__version_info__[:2]) < hi


def _renderer_class():
    """The Agg renderer with the text caches (made once, matplotlib imported here)."""
    if _RENDERER:
        return _RENDERER[0]
    from matplotlib.backends.backend_agg import RendererAgg

    if not _mirrors_matplotlib():
        _RENDERER.append(RendererAgg)
        return RendererAgg

    from matplotlib.backends.backend_agg import get_hinting_flag
    from matplotlib.font_manager import fontManager, get_font

    class SharedRendererAgg(RendererAgg):
        """:class:`~matplotlib.backends.backend_agg.RendererAgg` that keeps the font metrics and the glyph
        layout of the texts it draws (module docstring); its pixels are RendererAgg's."""

        def __init__(self, width, height, dpi):
            super().__init__(width, height, dpi)
            self._heights = {}  # font properties -> (ascent, descent, line gap) in pixels
            self._layouts = {}  # (font, size, string, ...) -> (font, FreeType's layout items)

        def _get_font_height_metrics(self, prop):
            # what matplotlib 3.11's Text._get_layout computes from the font's tables when the renderer has
            # no such method, at this renderer's dpi: the figure's, as the shared canvas makes a renderer for
            # each dpi the figure is drawn at (a text measured at another dpi through this renderer, by
            # Text.get_window_extent(dpi=...), would be measured at the renderer's: not done by savefig
            # without bbox_inches="tight", which is how share_renderer's figures are written)
            key = (tuple(prop.get_family()), prop.get_style(), prop.get_variant(), prop.get_weight(),
                   prop.get_stretch(), prop.get_size_in_points(), prop.get_file(), prop.get_math_fontfamily(),
                   self.dpi)
            metrics = self._heights.get(key)
            if metrics is None:
                metrics = None, None, None  # no table: matplotlib measures "lp" itself
                font = get_font(fontManager._find_fonts_by_props(prop))
                for table_name, linegap_key, ascent_key, descent_key in (
                        ("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
                        ("hhea", "lineGap", "ascent", "descent")):
                    table = font.get_sfnt_table(table_name)
                    if table is None:
                        continue
                    scale = 1 / font.get_sfnt_table("head")["unitsPerEm"] * prop.get_size_in_points() * self.dpi / 72
                    metrics = (table[ascent_key] * scale, -table[descent_key] * scale, table[linegap_key] * scale)
                    break
                self._heights[key] = metrics
            return metrics

        def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
            # RendererAgg.draw_text of matplotlib 3.11, FreeType's layout of each string kept
            if ismath:
                return self.draw_mathtext(gc, x, y, s, prop, angle)
            font = self._prepare_font(prop)
            features = mtext.get_fontfeatures() if mtext is not None else None
            language = mtext.get_language() if mtext is not None else None
            size = prop.get_size_in_points()
            flags = get_hinting_flag()
            key = (id(font), size, self.dpi, s, flags, None if features is None else tuple(features), language)
            kept = self._layouts.get(key)
            if kept is None or kept[0] is not font:  # the font is held beside its layout: its id is not reused
                kept = self._layouts[key] = (font, font._layout(s, flags=flags, features=features, language=language))
            self._draw_text_glyphs_and_boxes(
                gc, x, y, angle, ((item.ft_object, size, item.glyph_index, 0, 1, item.x, item.y) for item in kept[1]),
                [])

    _RENDERER.append(SharedRendererAgg)
    return SharedRendererAgg


def share_renderer(figures):
    """Give ``figures`` Agg canvases that share one renderer per (width, height, dpi); returns ``figures``.

    A renderer keeps the size of every text it has laid out and every mathtext formula it has
    parsed, and this one the fonts' height metrics and the layout of every string it drew (module
    docstring).  A set of figures of one shape and one style (the paper's ten) has most of its tick
    labels, legend entries and fonts in common, so with one renderer each is measured once rather
    than once per figure.  Drawing clears the renderer first: the files written are byte for byte
    those of separate renderers.  Draw (save) the figures one after the other, not concurrently.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer_class = _renderer_class()
    renderers = {}

    class SharedCanvas(FigureCanvasAgg):
        def get_renderer(self):
            w, h = self.get_width_height(physical=True)
            key = (w, h, self.figure.dpi)
            if key not in renderers:
                renderers[key] = renderer_class(w, h, self.figure.dpi)
            self.renderer, self._lastKey = renderers[key], key
            return self.renderer

    for fig in figures:
        SharedCanvas(fig)
    return figures
