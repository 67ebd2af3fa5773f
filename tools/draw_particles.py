"""Drawing particles as discs for the plot tools (tools/plot_snapshot.py,
tools/plot_layers.py): one EllipseCollection in data units, 3-D runs as a
front view with the nearer particles drawn last, the box outlined.
Imported by the scripts in tools/ (their own directory is on the import
path); the caller has chosen the matplotlib backend."""
import numpy as np

import matplotlib
from matplotlib.collections import EllipseCollection
from matplotlib.patches import Rectangle

LAYER_COLOURS = ("#1f4e9c", "#f2b701")  # alternating layers (thesis Figs 4.1, 4.11): dark blue, yellow
NO_LAYER_COLOUR = "#a0a0a0"  # grey: a particle without a layer (one that entered after t = 0)


def layer_colours(layer):
    """RGBA per particle of its layer index: the two colours alternate; a
    negative index (no layer) is grey."""
    layer = np.asarray(layer, dtype=int)
    palette = np.array([matplotlib.colors.to_rgba(c) for c in LAYER_COLOURS + (NO_LAYER_COLOUR,)])
    return palette[np.where(layer < 0, 2, layer % 2)].reshape(len(layer), 4)


def draw_particles(ax, pos, rad, colours, dim, width, height, px_per_m, edge_width, box_width):
    """Draws the particles `pos` [n, D], `rad` [n] with RGBA `colours` [n, 4]
    into ax over the box [0, width] x [0, height] (outlined with `box_width`
    points), with equal axes and a 2 % margin. In 3-D the x-y front view,
    seen from +z: particles sorted back (small z) to front. Edges of
    `edge_width` points only when the mean disc is wider than 6 pixels
    (`px_per_m`: pixels per metre of the figure), where they help to tell
    touching discs apart; on big beds they would blacken the picture."""
    order = np.arange(len(rad))
    if dim == 3:
        order = order[np.argsort(pos[:, 2], kind="stable")]
    d = 2.0 * rad[order]
    lw = edge_width if len(d) and float(np.mean(d)) * px_per_m > 6 else 0.0
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=pos[order, :2],
                                        offset_transform=ax.transData, facecolors=colours[order], edgecolors="k",
                                        linewidths=lw))
    ax.add_patch(Rectangle((0.0, 0.0), width, height, fill=False, edgecolor="k", linewidth=box_width, zorder=3))
    margin = 0.02 * max(width, height)
    ax.set_xlim(-margin, width + margin)
    ax.set_ylim(-margin, height + margin)
    ax.set_aspect("equal")
