units: {length: mm, time: ms, mass: g}
surfaces:
  skin: skin.ply
  muscle: muscle.ply
volumes:
  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}
  - name: muscle
    level: 1
    surfaces: [muscle]
    material: muscle
    muscle: {max_active_stress: 0.1, fibres: harmonic, origin: 'box:0,0,0,12,60,60', insertion: 'vertices:1,2,3'}
grid: {voxel_size: 0.5}
