# navigation suite: panda, family 'sphere', seed 6003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 44 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 123 mm; OMPL RRTConnect + IK goal: clear, 2.79 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.05779, 0.00313, 0.18384, -1.69626, -0.10637, 2.12764, 0.88193]
target: {position: [0.448, -0.2231, 0.335]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1154, position: [0.4939, -0.081, 0.4815]}
