# The skin block of the paper's Figure 2 and Table 2: a 60 x 60 x 4.5 mm block of soft tissue with
# one muscle inside. At 0.5 mm voxels it has 120 x 120 x 9 = 129,600 elements and 146,410 nodes.
units: {length: mm, time: ms, mass: g}

surfaces:
  skin: skin.ply
  muscle: muscle.ply
  skin_top: skin_top.ply
  skull: skull.ply

volumes:
  - name: skin
    level: 0
    surfaces: [skin]
    material: hypodermis
  - name: muscle
    level: 1
    surfaces: [muscle]
    material: muscle
    muscle: {max_active_stress: 0.1, nurbs: muscle.nurbs}

grid:
  voxel_size: 0.5
  samples_per_axis: 4
  min_inside_fraction: 0.5

# The paper's skin layers (section 4.2, Table 1): the stratum corneum as the epidermis of the
# elements at the top face, the dermis 1.8 mm below it, and the hypodermis (the skin volume's own
# material) the rest.
layers:
  volume: skin
  outer_surface: skin_top
  epidermis: {material: stratum_corneum, thickness: 0.02}
  layers:
    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}

# The block slides over the skull under it (section 4.4); its four side faces are rigid, standing in
# for the tissue around it. The visual surface is the outer skin surface (the default).
boundary:
  surfaces:
    - {surface: skull, kind: sliding, placement: external, max_angle: 90}
  rigid_regions:
    - {name: edges, box: {min: [0, 0, -1], max: [0.1, 60, 10]}}
  elastic_anchors:
    - {name: far_side, outside_box: {min: [-1, -1, -1], max: [59.9, 61, 10]}, stiffness: 0.0026}
    - {name: top, box: {min: [0, 0, 5], max: [60, 60, 6]}, stiffness: 1e-3}
