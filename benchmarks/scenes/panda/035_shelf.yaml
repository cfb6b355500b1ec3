# navigation suite: panda, family 'shelf', seed 3019 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 48 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 223 mm; OMPL RRTConnect + IK goal: clear, 10.41 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.01055, -0.06202, 0.08977, -2.41179, -0.10684, 1.89447, 0.72904]
target: {position: [0.7217, 0.1668, 0.6555]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3405, 0.772, 0.02], position: [0.7501, -0.0073, 0.2195], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.3405, 0.772, 0.02], position: [0.7501, -0.0073, 0.5389], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.3405, 0.772, 0.02], position: [0.7501, -0.0073, 0.8583], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.02, 0.772, 0.6588], position: [0.9101, -0.0152, 0.5389], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.3405, 0.02, 0.6588], position: [0.7314, -0.3828, 0.5389], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.3405, 0.02, 0.6588], position: [0.7688, 0.3683, 0.5389], rpy: [0.0, 0.0, -0.0497]}
  - {type: box, size: [0.3405, 0.02, 0.6588], position: [0.7501, -0.0073, 0.5389], rpy: [0.0, 0.0, -0.0497]}
