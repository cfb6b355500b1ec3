# navigation suite: xarm7, family 'overhang', seed 2001 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 30 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 145 mm; OMPL RRTConnect + IK goal: clear, 7.43 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.01686, -0.01276, -0.1228, 1.39989, 0.07116, 0.98266, 0.01708]
target: {position: [0.4645, -0.0443, 0.2321]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3957, 0.5151, 0.0205], position: [0.4885, -0.0287, 0.3489], rpy: [0.0, 0.0, -0.0763]}
  - {type: cylinder, radius: 0.0219, length: 0.451, position: [0.6419, -0.2724, 0.1132], rpy: [0.0, 0.0, -0.0763]}
  - {type: cylinder, radius: 0.0219, length: 0.451, position: [0.6772, 0.1888, 0.1132], rpy: [0.0, 0.0, -0.0763]}
