# navigation suite: panda, family 'sphere', seed 6013 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 53 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 70 mm; OMPL RRTConnect + IK goal: clear, 1.47 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.06215, 0.97225, 0.1092, -1.0462, 0.04413, 2.47357, 0.71416]
target: {position: [0.3591, -0.1668, 0.2237]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1263, position: [0.5547, -0.0628, 0.2675]}
