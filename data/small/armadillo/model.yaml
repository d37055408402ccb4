# The multi-material Stanford Armadillo of the paper's Figure 13 and Table 2 (README.md), written by
# hexflesh-prepare-example armadillo (prepare.sh). Millimetres, +y up (as in the source mesh), feet on
# y = 0: a soft body with a dermis under its surface and a stiffer core 6 mm inside it, standing on
# rigid feet under gravity (gravity.json).
units: {length: mm, time: ms, mass: g}

surfaces:
  body: body.ply
  core: core.ply

# The core is stiffer than any skin layer but far softer than tendon, so the limbs and belly sag
# around it.
materials:
  core: {youngs_modulus: 0.3, poisson_ratio: 0.49}

volumes:
  - {name: body, level: 0, surfaces: [body], material: hypodermis}
  - {name: core, level: 1, surfaces: [core], material: core}

grid:
  voxel_size: 2.5
  samples_per_axis: 10
  min_inside_fraction: 0.5

layers:
  volume: body
  outer_surface: body
  layers:
    - {name: dermis, material: dermis, start_depth: 0, thickness: 3}

# The soles are rigid: every node within 4 mm of the ground.
boundary:
  rigid_regions:
    - {name: feet, box: {min: [-64.31, -1.00, -57.90], max: [64.31, 4, 57.90]}}
