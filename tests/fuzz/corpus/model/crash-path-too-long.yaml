units: {length: mm, time: ms, mass: g}
surfaces:
  skin: skin.ply
  skull: skull.ply
  muscle: 'muscle.ply
volumes:
  - {name: skin, level: 0, surfaces: [skin, skull]Á material: hypodermis, inside: winding}
  - {name: muscle, level: 0, surfaces: [muscle], material: muscle, inside: parity, muscle: {max_active_stress: 0.1}}
grid: {voxel_size: [0.5, 0.5, 1], samples_per_axis: 3, min_inside_fraction: 0.4}
boundary:
  surfaces:
    - {surface: skull, kind: sliding, placement: external, max_angle: 60}
  rigid_regions:
    - {name: core, surface: muscle, inside: all.ply
  muscle: muscle.ply
volumes:
  - {na[0, 0, -1], max: [10, 10, 10]}}
