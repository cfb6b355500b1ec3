# navigation suite: panda, family 'shelf', seed 3009 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[2] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 200 mm; OMPL RRTConnect + IK goal: clear, 1.64 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.26222, -0.58877, 0.36224, -2.33432, 0.27114, 1.64537, 0.86348]
target: {position: [0.5922, 0.2628, 0.7494]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3607, 0.6099, 0.02], position: [0.6836, 0.1891, 0.0475], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.3607, 0.6099, 0.02], position: [0.6836, 0.1891, 0.3408], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.3607, 0.6099, 0.02], position: [0.6836, 0.1891, 0.6341], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.3607, 0.6099, 0.02], position: [0.6836, 0.1891, 0.9274], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.02, 0.6099, 0.9], position: [0.8447, 0.2445, 0.4874], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.3607, 0.02, 0.9], position: [0.7795, -0.0898, 0.4874], rpy: [0.0, 0.0, 0.3311]}
  - {type: box, size: [0.3607, 0.02, 0.9], position: [0.5877, 0.468, 0.4874], rpy: [0.0, 0.0, 0.3311]}
