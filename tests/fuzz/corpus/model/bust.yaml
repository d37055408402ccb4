# The Demosthenes bust (README.md): a real photoscan, open at its base, voxelised without any mesh
# repair. Its surface is not closed, so `inside: auto` decides the inside by generalised winding
# numbers (hexflesh-voxelise --check-meshes says so). Millimetres, +y up, base on y = 0: a soft body
# standing on a rigid base under gravity (gravity.json).
units: {length: mm, time: ms, mass: g}

surfaces:
  bust: bust.obj

volumes:
  - {name: bust, level: 0, surfaces: [bust], material: hypodermis, inside: auto}

grid:
  voxel_size: 10
  samples_per_axis: 4
  min_inside_fraction: 0.5

# The base is rigid: every node within 15 mm of the plane it stands on.
boundary:
  rigid_regions:
    - {name: base, box: {min: [-200, -1, -200], max: [200, 15, 200]}}
