"""Draws one PNG picture of a tangle snapshot: an oblique view and a top view side by side.

usage: render_snapshot.py SPHERES_VTP PNG TITLE [--boundaries BOUNDARIES_VTP] [--max-spheres N]

SPHERES_VTP is a sphere snapshot as tangle writes it (ASCII VTK PolyData: the centres as
points, the point fields radius and particle_id); BOUNDARIES_VTP the walls and rods of that
snapshot (polygons with the cell field boundary_kind: 0 wall, 1 rod). Spheres are discs of
their radius coloured by particle; above N spheres (default 250000) an evenly spaced subset is
drawn.
"""
import argparse
import sys
import xml.etree.ElementTree as ElementTree

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from mpl_toolkits.mplot3d import proj3d  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

WALL, ROD = 0, 1
# tab20 with its ten dark hues first, then the ten light ones: consecutive ids differ in hue.
PARTICLE_COLOURS = plt.get_cmap("tab20")(np.r_[0:20:2, 1:20:2])
WALL_EDGE, WALL_FACE, ROD_COLOUR = (0.35, 0.35, 0.4, 0.8), (0.5, 0.5, 0.6, 0.06), np.array([0.45, 0.45, 0.5])


def numbers(array, dtype=float):
    return np.array(array.text.split(), dtype=dtype)


def read_piece(path):
    piece = ElementTree.parse(path).getroot().find("PolyData/Piece")
    if piece is None:
        raise ValueError(f"{path}: not a VTK PolyData file")
    return piece


def named(piece, section, name):
    array = next((a for a in piece.iterfind(f"{section}/DataArray") if a.get("Name") == name), None)
    if array is None:
        raise ValueError(f"no {section} field {name}")
    return array


def read_spheres(path):
    """Centres (n, 3), radii and particle ids of a sphere snapshot."""
    piece = read_piece(path)
    centres = numbers(piece.find("Points/DataArray")).reshape(-1, 3)
    radius = numbers(named(piece, "PointData", "radius"))
    particle = numbers(named(piece, "PointData", "particle_id"), int)
    return centres, radius, particle


def read_boundaries(path):
    """(kind, corners (k, 3)) of every polygon of a boundary snapshot."""
    piece = read_piece(path)
    points = numbers(piece.find("Points/DataArray")).reshape(-1, 3)
    connectivity = numbers(named(piece, "Polys", "connectivity"), int)
    offsets = numbers(named(piece, "Polys", "offsets"), int)
    kinds = numbers(named(piece, "CellData", "boundary_kind"), int)
    starts = np.r_[0, offsets[:-1]]
    return [(kind, points[connectivity[a:b]]) for kind, a, b in zip(kinds, starts, offsets)]


def extent(centres, radius, polygons):
    """Lower and upper corners of a box around the spheres and the boundaries, with a margin."""
    lower, upper = (centres - radius[:, None]).min(0), (centres + radius[:, None]).max(0)
    for _, corners in polygons:
        lower, upper = np.minimum(lower, corners.min(0)), np.maximum(upper, corners.max(0))
    margin = 0.02 * (upper - lower).max()
    return lower - margin, upper + margin


def frame(oblique, top, lower, upper):
    oblique.set_proj_type("ortho")
    oblique.view_init(elev=25, azim=-60)
    oblique.set_xlim(lower[0], upper[0])
    oblique.set_ylim(lower[1], upper[1])
    oblique.set_zlim(lower[2], upper[2])
    oblique.set_aspect("equal")
    top.set_xlim(lower[0], upper[0])
    top.set_ylim(lower[1], upper[1])
    top.set_aspect("equal", adjustable="box")
    for ax, title in ((oblique, "oblique view"), (top, "top view")):
        ax.set_title(title)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    oblique.set_zlabel("z [m]")


def shaded(polygons):
    """A grey per face, lighter the more the face looks at the light."""
    light = np.array([-0.4, -0.7, 0.6]) / np.linalg.norm([-0.4, -0.7, 0.6])
    colours = []
    for corners in polygons:
        normal = np.cross(corners[1] - corners[0], corners[2] - corners[1])
        facing = abs(normal.dot(light)) / max(np.linalg.norm(normal), 1e-300)
        colours.append((*(ROD_COLOUR * (0.6 + 0.5 * facing)).clip(0, 1), 0.85))
    return colours


def draw_boundaries(oblique, top, polygons):
    """Walls as faint faces under the spheres and outlines over them; rods as solid cylinders."""
    walls = [c for kind, c in polygons if kind == WALL]
    rods = [c for kind, c in polygons if kind == ROD]
    if walls:
        oblique.add_collection3d(Poly3DCollection(walls, facecolors=WALL_FACE, edgecolors="none", zorder=1))
        outlines = [np.vstack([c, c[:1]]) for c in walls]
        oblique.add_collection3d(Line3DCollection(outlines, colors=WALL_EDGE, linewidths=1.0, zorder=3))
        top.add_collection(PolyCollection([c[:, :2] for c in walls], facecolors=WALL_FACE, edgecolors="none", zorder=1))
        top.add_collection(PolyCollection([c[:, :2] for c in walls], facecolors="none", edgecolors=[WALL_EDGE],
                                          linewidths=1.0, zorder=3))
    if rods:
        oblique.add_collection3d(Poly3DCollection(rods, facecolors=shaded(rods), edgecolors="none", zorder=4))
        top.add_collection(PolyCollection([c[:, :2] for c in rods], facecolors=[(*ROD_COLOUR * 0.8, 0.9)],
                                          edgecolors="none", zorder=4))


def points_per_metre(oblique, top, lower, upper):
    """The drawn scale of each view [points/m], read from the laid-out figure.

    The oblique view is an orthographic projection of equal scale on every axis: the squared
    drawn lengths of the three unit axes add up to twice the squared scale."""
    to_points = 72.0 / top.figure.dpi
    (x0, y0), (x1, _) = top.transData.transform([(lower[0], lower[1]), (upper[0], lower[1])])
    top_scale = (x1 - x0) / (upper[0] - lower[0]) * to_points
    centre, step = (lower + upper) / 2, (upper - lower).max() / 4
    ends = np.vstack([centre, centre + step * np.eye(3)])
    xs, ys, _ = proj3d.proj_transform(ends[:, 0], ends[:, 1], ends[:, 2], oblique.get_proj())
    drawn = oblique.transData.transform(np.column_stack([xs, ys]))
    lengths = np.linalg.norm(drawn[1:] - drawn[0], axis=1)
    return np.sqrt((lengths ** 2).sum() / 2) / step * to_points, top_scale


def draw_spheres(ax, centres, radius, colours, scale, **style):
    """Discs of the spheres' diameters at the given scale [points/m], at least a pixel across."""
    diameter = np.maximum(2 * radius * scale, 72.0 / ax.figure.dpi)
    coordinates = (centres[:, 0], centres[:, 1], centres[:, 2]) if ax.name == "3d" else (centres[:, 0], centres[:, 1])
    ax.scatter(*coordinates, s=diameter ** 2, c=colours, marker="o", linewidths=0, rasterized=True, **style)


def render(png, title, spheres, polygons, max_spheres):
    """Draws the two views of the spheres (at most max_spheres of them) and the boundaries."""
    centres, radius, particle = spheres
    lower, upper = extent(centres, radius, polygons)
    count, particles = len(radius), len(np.unique(particle))
    stride = -(-count // max(max_spheres, 1))
    centres, radius, particle = centres[::stride], radius[::stride], particle[::stride]
    fig = plt.figure(figsize=(13, 6.5), dpi=120)
    oblique = fig.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    top = fig.add_subplot(1, 2, 2)
    frame(oblique, top, lower, upper)
    shown = f", 1 in {stride} drawn" if stride > 1 else ""
    fig.suptitle(f"{title}\n{count} spheres in {particles} particles{shown}")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.08, top=0.86, wspace=0.12)
    draw_boundaries(oblique, top, polygons)
    fig.canvas.draw()  # lays the views out, which fixes their scales
    oblique_scale, top_scale = points_per_metre(oblique, top, lower, upper)
    colours = PARTICLE_COLOURS[particle % len(PARTICLE_COLOURS)]
    draw_spheres(oblique, centres, radius, colours, oblique_scale, depthshade=False, zorder=2)
    by_height = np.argsort(centres[:, 2])  # the highest spheres on top
    draw_spheres(top, centres[by_height], radius[by_height], colours[by_height], top_scale, zorder=2)
    frame(oblique, top, lower, upper)  # the scatter must not move the limits
    fig.savefig(png)


def main(argv):
    parser = argparse.ArgumentParser(prog="render_snapshot.py", description=__doc__.split("\n")[0])
    parser.add_argument("spheres")
    parser.add_argument("png")
    parser.add_argument("title")
    parser.add_argument("--boundaries")
    parser.add_argument("--max-spheres", type=int, default=250000)
    args = parser.parse_args(argv[1:])
    try:
        spheres = read_spheres(args.spheres)
        polygons = read_boundaries(args.boundaries) if args.boundaries else []
    except (OSError, ValueError, ElementTree.ParseError) as error:
        sys.stderr.write(f"render_snapshot.py: cannot read the snapshot: {error}\n")
        return 1
    if len(spheres[1]) == 0:
        sys.stderr.write(f"{args.spheres}: no spheres to draw\n")
        return 1
    render(args.png, args.title, spheres, polygons, args.max_spheres)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
