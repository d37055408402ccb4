# Two visual surfaces bound by the blended binding (docs/stages/bind.md, "Blended binding").
units: {length: mm, time: ms, mass: g}
surfaces:
  skin: skin.ply
  skin_top: skin_top.ply
volumes:
  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}
grid: {voxel_size: 0.5, samples_per_axis: 2}
visual_surfaces: [skin_top, skin]
binding: blended
