# navigation suite: panda, family 'bin', seed 4004 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 8.40 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.4683, 0.82593, 0.7251, -1.4504, 0.09582, 2.43346, 0.67053]
target: {position: [0.5123, 0.2936, 0.1919]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.619, 0.6399, 0.04], position: [0.5135, 0.2216, 0.0268], rpy: [0.0, 0.0, 0.3033]}
  - {type: box, size: [0.3574, 0.3783, 0.0192], position: [0.5135, 0.2216, 0.0564], rpy: [0.0, 0.0, 0.3033]}
  - {type: box, size: [0.0192, 0.3783, 0.246], position: [0.3521, 0.1711, 0.1798], rpy: [0.0, 0.0, 0.3033]}
  - {type: box, size: [0.0192, 0.3783, 0.246], position: [0.6749, 0.2721, 0.1798], rpy: [0.0, 0.0, 0.3033]}
  - {type: box, size: [0.319, 0.0192, 0.246], position: [0.5671, 0.0502, 0.1798], rpy: [0.0, 0.0, 0.3033]}
  - {type: box, size: [0.319, 0.0192, 0.246], position: [0.4598, 0.3929, 0.1798], rpy: [0.0, 0.0, 0.3033]}
