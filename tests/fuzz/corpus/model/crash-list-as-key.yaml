units: {length: mm, time: ms, mass: g}
surfaces:
  skin: skin.ply
  skull: skull.ply
  muscle: muscle.ply
volumes:
  - {n&ame: skin, level: 0, surfaces:in s k,[skull], material: hypodermis, inside: winding}
  - {name: muscle, level: 0, surfaces: [mus도도도도도도도도도도도도도도도도cle], material: muscle, inside: parity, muscle: {max_max: [10, 10, 10]}}
