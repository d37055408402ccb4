# The forehead of issue 9 from BodyParts3D meshes (README.md), written by
# hexflesh-prepare-example forehead (prepare.sh). Soft tissue 6 mm thick in front of the frontal bone,
# the frontalis, procerus, corrugator supercilii and orbicularis oculi on each side (their NURBS fitted
# by prepare.sh), and the galea aponeurotica that the top of the frontalis inserts into; the tissue slides
# over the bone, is held at the side cut faces and elastically, by the scalp, at the top one.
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

# The tissue slides over the frontal bone (section 4.4). Below the galea the nodes of the side faces, where
# the forehead was cut out of the head, are rigid, standing in for the temples. Above it, and on the top
# and back faces, the scalp goes on: the galea aponeurotica runs over the vault to the occipitalis, which
# holds it. An elastic anchor stands in for that path (README.md, "The
# frontalis's anchor"; hexflesh-prepare-example derives it from the BodyParts3D meshes): the galea, tendon
# (E 24 MPa) 2.0 mm thick over 218.3 mm of the vault in the midline, in series with the relaxed
# occipitalis bellies (muscle, E 0.5 MPa) 1.43 mm thick, 42.9 mm long and 90.2 mm wide together,
# which take the force of the cut's 90.0 mm; spread over the cut face's 6.0 mm: 0.002585 MPa/mm.
# The brows (the bottom face) are free: the frontalis inserts into their skin, and the lax eyelid skin
# below does not hold them, so they rise when it contracts.
boundary:
  surfaces:
    - {surface: bone, kind: sliding, placement: external, max_angle: 90}
  rigid_regions:
    - {name: right_temple, box: {min: [-145.44, -202.27, 1532.00], max: [-45.44, -40.00, 1595.00]}}
    - {name: left_temple, box: {min: [44.18, -202.27, 1532.00], max: [144.18, -40.00, 1595.00]}}
  elastic_anchors:
    - {name: scalp, outside_box: {min: [-45.44, -202.27, 1532.00], max: [44.18, -141.00, 1611.00]}, stiffness: 0.002585}

visual_surfaces: [skin_outer]
