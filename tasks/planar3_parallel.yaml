# The paper's Figure 4, right: same start and target, parallelism field with weight 0.1.
robot: ../robots/planar3.yaml
map: ../maps/planar3.npz
start: home
target: {position: [0.2, 2.0, 0.0]}
duration: 3.0
hold: 2.0
dt: 0.01
fields:
  target: {weight: 1.0}
  parallelism: {weight: 0.1}
