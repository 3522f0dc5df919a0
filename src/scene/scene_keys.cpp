#include "src/scene/scene_keys.hpp"

#include "src/scene/shapes.hpp"

namespace tangle {

void add_scene_keys(schema::Schema& s) {
  using namespace schema;
  const std::vector<std::string> rect = {"rectangle"}, circ = {"circle"};
  std::vector<std::string> kinds;
  for (const ShapeKind& k : shape_kinds()) kinds.push_back(k.name);

  s.add({"scene", Layout::Table, true, "General information about the scene."});
  s.add(of_type(Type::String, "scene", "name", "\"scene\"", "", "Name of the scene, used in outputs."));

  s.add({"materials", Layout::NamedTables, false,
         "Elastic materials, one table `[materials.NAME]` each; shapes refer to them by name."});
  s.add({bounded(flt("materials", "young_modulus", "", "Pa", "Young's modulus E."), open(0)),
         bounded(flt("materials", "poisson_ratio", "", "-", "Poisson's ratio nu."), open(-1), open(0.5)),
         bounded(flt("materials", "density", "", "kg/m^3", "Mass density rho."), open(0))});

  s.add({"shapes", Layout::NamedTables, false,
         "Particle shapes, one table `[shapes.NAME]` each: the backbone (its kind and the kind's own keys), its "
         "discretisation into spheres and the wire section of the bonds. A key that does not apply to the "
         "shape's kind or section is an error."});
  s.add(enm("shapes", "kind", kinds, "", "Backbone of the shape."));
  s.add(only_entry_of(of_type(Type::String, "shapes", "material", "", "", "Name of the shape's material."),
                      "materials"));
  s.add(shape_kind_keys());
  s.add({bounded(flt("shapes", "sphere_diameter", "0.45e-3", "m", "Sphere diameter d."), open(0),
                 closed(kLargestParticleSize)),
         copy_of(bounded(flt("shapes", "spacing", "", "m",
                             "Largest sphere spacing s along the backbone; at most sphere_diameter."),
                         open(0), closed(kLargestParticleSize)),
                 "sphere_diameter"),
         enm("shapes", "section", {"rectangle", "circle"}, "\"rectangle\"", "Wire cross-section of the bonds."),
         when(bounded(flt("shapes", "wire_width", "0.48e-3", "m",
                          "Rectangle side along the shape's plane normal (section axis e1)."),
                      open(0), closed(kLargestParticleSize)),
              "section", rect),
         when(bounded(flt("shapes", "wire_thickness", "0.43e-3", "m",
                          "Rectangle side in the shape's plane (section axis e2)."),
                      open(0), closed(kLargestParticleSize)),
              "section", rect),
         when(bounded(flt("shapes", "wire_diameter", "0.45e-3", "m", "Diameter of the circular wire."), open(0),
                   closed(kLargestParticleSize)),
              "section", circ),
         bounded(flt("shapes", "yield_stress", "0.0", "Pa",
                     "Yield stress sigma_y of the bending plastic hinge; 0 = elastic bending."),
                 closed(0))});

  s.add({"particles", Layout::ArrayOfTables, false,
         "Placed particles, one `[[particles]]` entry each: a shape moved to a position and rotated."});
  s.add({named_by_index(of_type(Type::String, "particles", "name", "", "", "Unique name of the particle."), "p"),
         of_type(Type::String, "particles", "shape", "", "", "Name of the particle's shape."),
         of_type(Type::Vec3, "particles", "position", "[0.0, 0.0, 0.0]", "m",
                 "Position of the particle-frame origin in the world."),
         of_type(Type::Vec3, "particles", "rotation", "[0.0, 0.0, 0.0]", "deg",
                 "Rotation vector (axis times angle) from the particle frame to the world.")});

  s.add({"groups", Layout::ArrayOfTables, false,
         "Named sets of spheres with a boundary condition, one `[[groups]]` entry each. A group takes the "
         "spheres of its particles that lie in its box (when a box is given); a group that selects no sphere "
         "is an error."});
  s.add({of_type(Type::String, "groups", "name", "", "", "Unique name of the group."),
         optional(of_type(Type::StringList, "groups", "particles", "", "", "Names of the group's particles; left out: "
                          "every particle."),
                  "all particles"),
         optional(of_type(Type::Vec3, "groups", "box_min", "", "m",
                          "Lower corner of the world box the spheres must lie in at build time (with box_max)."),
                  "no box"),
         optional(of_type(Type::Vec3, "groups", "box_max", "", "m", "Upper corner of the world box (with box_min)."),
                  "no box"),
         enm("groups", "motion", {"clamp", "velocity"}, "\"clamp\"",
             "Boundary condition: clamp (all 6 DOF fixed) or a prescribed velocity."),
         when(of_type(Type::Vec3, "groups", "velocity", "", "m/s", "Prescribed velocity of the group."), "motion",
              {"velocity"}),
         when(bounded(flt("groups", "ramp_time", "0.0", "s",
                          "The velocity is reached smoothly (S-curve) over this time; 0 = at once."),
                      closed(0)),
              "motion", {"velocity"})});

  s.add({"output", Layout::Table, true, "What a run writes and where."});
  s.add({of_type(Type::String, "output", "directory", "\"out\"", "",
                 "Directory of the run's results (`tangle run --out` overrides it)."),
         of_type(Type::Bool, "output", "vtk", "true", "", "Write VTK snapshots."),
         of_type(Type::Bool, "output", "plots", "true", "", "Draw plots of the results."),
         bounded(of_type(Type::Int, "output", "snapshots", "20", "",
                         "VTK snapshots over the run, the first and last included (0 = none)."),
                 closed(0))});
}

}  // namespace tangle
