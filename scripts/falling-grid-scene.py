#!/usr/bin/env python3
"""Writes the speed race's bond-dominated scene to standard output: staples (theta 90 deg) on a
regular nx x ny x nz grid above a floor, every other one (checkerboard) turned 90 deg about z so
that no two touch, falling under gravity for a fixed duration. Nearly all of a step's work is in
the bonds, the opposite of a settled pile, where contacts weigh more.

    scripts/falling-grid-scene.py [--grid 10 10 4] [--duration 2e-4] > grid.toml
    scripts/bench-lammps.sh grid.toml
"""
import argparse

PITCH = (14e-3, 8e-3, 7e-3)  # m, wider than a staple's crown (12.27 mm) along x


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, nargs=3, default=[10, 10, 4], metavar=("NX", "NY", "NZ"))
    parser.add_argument("--duration", type=float, default=2e-4, help="simulated time [s]")
    args = parser.parse_args()
    nx, ny, nz = args.grid
    count = nx * ny * nz
    print(f"""# {count} staples (theta 90 deg) on a {nx} x {ny} x {nz} grid falling towards a floor,
# written by scripts/falling-grid-scene.py.
[scene]
name = "falling-grid"

[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850.0

[shapes.staple]
kind = "staple"
theta = 90.0

[contact]
law = "hertz"
normal_stiffness = 1e5
friction = 0.3
restitution = 0.3

[gravity]
acceleration = [0.0, 0.0, -9.81]

[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[solver]
duration = {args.duration!r}
""")
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                x = (i - (nx - 1) / 2) * PITCH[0]
                y = (j - (ny - 1) / 2) * PITCH[1]
                z = (k + 1) * PITCH[2]
                turn = 90.0 if (i + j + k) % 2 else 0.0
                print(f"[[particles]]\nshape = \"staple\"\nposition = [{x:.6g}, {y:.6g}, {z:.6g}]\n"
                      f"rotation = [0.0, 0.0, {turn}]")


if __name__ == "__main__":
    main()
