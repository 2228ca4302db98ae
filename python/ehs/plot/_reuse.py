# SPDX-License-Identifier: BSD-3-Clause
"""Figures kept per layout and drawn again for the next run of the same layout.

Building a figure (axes, spines, tick objects) and its first draw (tick labels laid out, text
metrics measured) cost about as much as drawing it twice more; a worker that draws eleven
position figures of the same size builds the axes once. A kept figure is reset to the state it
had right after its axes were made (what `build` returned): the artists added since are removed,
the data limits recomputed, autoscaling back on, the tick locators and formatters that saving
froze (save()'s _freeze_ticks) put back, the titles emptied. What the figure functions draw after
that is exactly what a fresh figure gets (tests/cli/test_plots.py compares the SVG of both).
"""
from matplotlib.backends.backend_agg import FigureCanvasAgg

_LOCS = ("left", "center", "right")


class _Layout:
    def __init__(self, fig, axes):
        self.fig, self.axes = fig, axes
        # One Agg canvas for the figure's life: its renderer, and the text metrics cached for that
        # renderer, are reused by every PNG of this layout (savefig finds print_png on it).
        FigureCanvasAgg(fig)
        self.static = {ax: set(_data_artists(ax)) for ax in fig.axes}
        self.tickers = [(axis, axis.get_major_locator(), axis.get_major_formatter(), axis.get_minor_locator(),
                         axis.get_minor_formatter()) for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)]

    def reset(self):
        for ax, keep in self.static.items():
            for a in _data_artists(ax):
                if a not in keep:
                    a.remove()
            for loc in _LOCS:
                ax.set_title("", loc=loc)
            ax.relim()
            ax.set_autoscale_on(True)
        for axis, major, fmt, minor, minor_fmt in self.tickers:
            axis.set_major_locator(major)
            axis.set_major_formatter(fmt)
            axis.set_minor_locator(minor)
            axis.set_minor_formatter(minor_fmt)
        if self.fig._suptitle is not None:
            self.fig._suptitle.set_text("")


def _data_artists(ax):
    return [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images, *ax.artists]


class FigureCache:
    """Figures by layout key (kind and size: equal keys must mean equal axes). Not thread-safe;
    one per process. The figures it returns are drawn over by the next call with the same key,
    so save a figure before asking for the next one."""

    def __init__(self):
        self._layouts = {}

    def get(self, key, build):
        """(fig, axes) for `key`: build() -> (fig, axes) the first time, the kept ones reset after."""
        lay = self._layouts.get(key)
        if lay is None:
            lay = self._layouts[key] = _Layout(*build())
        else:
            lay.reset()
        return lay.fig, lay.axes


def figure_and_axes(cache, key, build):
    """build() -> (fig, axes) when there is no cache, else the cache's figure for key."""
    if cache is None:
        return build()
    return cache.get(key, build)
