#pragma once
// The bundle scenes of the end-to-end tests.

namespace tangle {

// Twelve heavy staples (weight ratio 1e7, stiffer contacts to carry it) in a small box, with
// short settling stages and a short, fast pull: every stage in seconds.
inline const char* const kSmallPile = R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850.0
[shapes.staple]
kind = "staple"
theta = 60.0
[contact]
normal_stiffness = 1e6
friction = 0.3
[bundle_test]
shape = "staple"
count = 12
seed = 3
box = [32e-3, 16e-3, 8e-3]
weight_ratio = 1e7
settle_time = 2.0
settle_energy = 0.01
settle_force = 0.5
claw_rods = 3
claw_separation = 20e-3
claw_speed = 0.2
pull_speed = 0.3
sample_strain = 0.01
snapshot_strain = 0.1
max_strain = 0.3
[solver]
mass_scale = 1e4
[output]
plots = false
)";

}  // namespace tangle
