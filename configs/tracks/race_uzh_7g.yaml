# The 7-gate UZH race track of the Agilicious paper's race experiment.
# Gate poses are the numbers of shared/data/external/togt-planner/race_uzh_7g_multiprisma.yaml (FSC-Lab
# TOGT-Planner, MIT licence), restated here so that the main flight needs nothing outside the repository.
# Gate frame: rotation rpy (degrees, applied as Rz(yaw) Ry(pitch) Rx(roll)); its local z axis is the direction of
# passage, its local x and y axes span the opening.
# shape: rectangle (width x height), triangle (base `width` along gate y at gate x = -height/2, apex at
#        x = +height/2), pentagon (radius),
#        hexagon (side = circumradius), ball (radius: the path must pass within it).
start: [-5.0, 4.5, 1.2]
end: [4.75, -0.9, 1.2]
tolerance: 0.1   # [m] added to every opening when judging a passage (the vehicle centre is judged)
gates:
  - {name: Gate1, shape: triangle,  position: [-1.1, -1.6, 3.6], rpy: [0.0, -90.0, 0.0],    width: 2.4, height: 2.4}
  - {name: Gate2, shape: rectangle, position: [9.2, 6.6, 1.0],   rpy: [0.0, -90.0, -20.0],  width: 2.4, height: 2.4}
  - {name: Gate3, shape: pentagon,  position: [9.2, -4.0, 1.2],  rpy: [0.0, -90.0, -130.0], radius: 2.0}
  - {name: Gate4, shape: rectangle, position: [-4.5, -6.0, 3.5], rpy: [0.0, -90.0, 180.0],  width: 2.4, height: 2.4}
  - {name: Gate5, shape: rectangle, position: [-4.5, -6.0, 0.8], rpy: [0.0, -90.0, 0.0],    width: 2.4, height: 2.4}
  - {name: Gate6, shape: hexagon,   position: [4.75, -0.9, 1.2], rpy: [0.0, -90.0, 70.0],   side: 1.5}
  - {name: Gate7, shape: ball,      position: [-2.8, 6.8, 1.2],  radius: 0.3}
