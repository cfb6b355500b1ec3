# navigation suite: panda, family 'shelf', seed 3016 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 73 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 214 mm; OMPL RRTConnect + IK goal: clear, 3.14 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.08869, -0.36028, -0.13865, -1.90501, -0.1155, 1.7371, 0.91486]
target: {position: [0.5419, 0.5029, 0.2949]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3428, 0.8549, 0.02], position: [0.6601, 0.2821, 0.1833], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3428, 0.8549, 0.02], position: [0.6601, 0.2821, 0.4685], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3428, 0.8549, 0.02], position: [0.6601, 0.2821, 0.7537], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.02, 0.8549, 0.5903], position: [0.8146, 0.3288, 0.4685], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3428, 0.02, 0.5903], position: [0.781, -0.1175, 0.4685], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3428, 0.02, 0.5903], position: [0.5393, 0.6817, 0.4685], rpy: [0.0, 0.0, 0.2937]}
