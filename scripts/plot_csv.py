"""Draws one PNG line plot from columns of a CSV file (used by the tangle CLI).

usage: plot_csv.py CSV PNG X_COLUMN Y_COLUMN[,Y_COLUMN...] TITLE XLABEL YLABEL
                   [--markers] [--points] [--logx] [--logy] [--failed TEXT]

--points draws markers without lines; on a logarithmic axis, values <= 0 are left out.
--failed TEXT: a cell reading TEXT is a failed run, marked by a red cross on the x axis.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 8:
        sys.stderr.write(__doc__)
        return 2
    csv_path, png_path, x_col, y_cols, title, xlabel, ylabel = argv[1:8]
    options = argv[8:]
    failed_text = None
    if "--failed" in options:
        at = options.index("--failed")
        failed_text = options[at + 1] if at + 1 < len(options) else None
        del options[at:at + 2]
    flags = set(options)
    markers, points = "--markers" in flags, "--points" in flags
    log_x, log_y = "--logx" in flags, "--logy" in flags
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.stderr.write(f"{csv_path}: no rows to plot\n")
        return 1
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    shapes = "osD^vx"
    failed_xs = []
    for index, y_col in enumerate(y_cols.split(",")):
        xs, ys = [], []
        for row in rows:
            if failed_text is not None and row.get(y_col) == failed_text:
                try:
                    failed_xs.append(float(row[x_col]))
                except (KeyError, ValueError, TypeError):
                    pass
                continue
            try:
                x, y = float(row[x_col]), float(row[y_col])
            except (KeyError, ValueError, TypeError):
                continue  # a missing value (e.g. a failed run) leaves a gap
            if (log_x and x <= 0) or (log_y and y <= 0):
                continue
            xs.append(x)
            ys.append(y)
        marker = shapes[index % len(shapes)]
        style = marker if points else (marker + "-" if markers else "-")
        ax.plot(xs, ys, style, ms=4 if points else 3, lw=1.2, label=y_col)
    if failed_xs:
        ax.plot(failed_xs, [0.0] * len(failed_xs), "x", color="red", ms=8, mew=2, clip_on=False,
                transform=ax.get_xaxis_transform(), label="failed run")
    if log_x:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if len(y_cols.split(",")) > 1 or failed_xs:
        ax.legend()
    fig.tight_layout()
    fig.savefig(png_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
