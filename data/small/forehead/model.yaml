# The forehead of issue 9 from BodyParts3D meshes (README.md), written by
# hexflesh-prepare-example forehead (prepare.sh). Soft tissue 6 mm thick in front of the frontal bone,
# the frontalis, procerus, corrugator supercilii and orbicularis oculi on each side (their NURBS fitted
# by prepare.sh), and the galea aponeurotica anchoring the top of the frontalis; the tissue slides over
# the bone and is held at the top and side cut faces.
units: {length: mm, time: ms, mass: g}

surfaces:
  tissue: tissue.ply
  skin_outer: skin_outer.ply
  bone: frontal_bone.ply
  galea: galea.ply
  frontalis_left: frontalis_left.ply
  frontalis_right: frontalis_right.ply
  procerus_left: procerus_left.ply
  procerus_right: procerus_right.ply
  corrugator_left: corrugator_left.ply
  corrugator_right: corrugator_right.ply
  orbicularis_oculi_left: orbicularis_oculi_left.ply
  orbicularis_oculi_right: orbicularis_oculi_right.ply

volumes:
  - {name: skin, level: 0, surfaces: [tissue], material: hypodermis}
  - name: frontalis_left
    level: 1
    surfaces: [frontalis_left]
    material: muscle
    muscle: {max_active_stress: 0.3, fibres: harmonic, origin: 'box:-100,-300,1598,100,0,1700', insertion: 'box:-100,-300,1400,100,0,1548'}
  - name: frontalis_right
    level: 1
    surfaces: [frontalis_right]
    material: muscle
    muscle: {max_active_stress: 0.3, fibres: harmonic, origin: 'box:-100,-300,1598,100,0,1700', insertion: 'box:-100,-300,1400,100,0,1548'}
  - name: procerus_left
    level: 1
    surfaces: [procerus_left]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: procerus_left.nurbs}
  - name: procerus_right
    level: 1
    surfaces: [procerus_right]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: procerus_right.nurbs}
  - name: corrugator_left
    level: 1
    surfaces: [corrugator_left]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: corrugator_left.nurbs}
  - name: corrugator_right
    level: 1
    surfaces: [corrugator_right]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: corrugator_right.nurbs}
  - name: orbicularis_oculi_left
    level: 1
    surfaces: [orbicularis_oculi_left]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: orbicularis_oculi_left.nurbs}
  - name: orbicularis_oculi_right
    level: 1
    surfaces: [orbicularis_oculi_right]
    material: muscle
    muscle: {max_active_stress: 0.3, nurbs: orbicularis_oculi_right.nurbs}
  - {name: galea, level: 1, surfaces: [galea], material: tendon}

grid:
  voxel_size: 0.5
  samples_per_axis: 4
  min_inside_fraction: 0.5

# The skin layers of the paper (section 4.2, Table 1), measured from the outer skin surface: the
# stratum corneum as the epidermis of the surface elements, the dermis 1.8 mm below it, the
# hypodermis (the skin volume's own material) the rest down to the bone.
layers:
  volume: skin
  outer_surface: skin_outer
  epidermis: {material: stratum_corneum, thickness: 0.02}
  layers:
    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}

# The tissue slides over the frontal bone (section 4.4); the nodes on the top and side faces where the
# forehead was cut out of the head are rigid, standing in for the scalp and temples around it. The brows
# (the bottom face) are free: the frontalis inserts into their skin, and the lax eyelid skin below
# does not hold them, so they rise when it contracts.
boundary:
  surfaces:
    - {surface: bone, kind: sliding, placement: external, max_angle: 90}
  rigid_regions:
    - {name: cut_faces, outside_box: {min: [-45.44, -202.27, 1532.00], max: [44.18, -140.29, 1611.71]}}

visual_surfaces: [skin_outer]
