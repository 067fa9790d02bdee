"""A robot in the browser: ``armswing robot show CONFIG`` and ``armswing replay DIR --web``.

Both serve a 3D scene with `viser <https://viser.studio>`_ (a web server and a three.js
page; no display needed on the serving machine) and print its address; the page stays
until Ctrl-C. The scene is drawn from the compiled MuJoCo model of the robot
(:func:`~armswing.robot.mujoco_model.build_mujoco_model`), so it shows what the simulator
simulates:

- every geom of the robot: boxes and spheres as viser primitives; capsules, cylinders and
  ellipsoids as triangle meshes; meshes with the model's compiled vertices; each geom on a
  scene node of its MuJoCo body, placed by the body's pose after ``mj_kinematics``;
- markers of the config, from Pinocchio (the controller's model): the two foot (sole)
  frames with their sole corners (``contact.corners_in_foot_m``) and outline, the torso
  frame, the whole-body CoM and its ground projection; and the swing joints' axes
  (``arms.swing_joints``) as arrows along MuJoCo's joint axis from its anchor;
- a grid for the floor.

``robot show`` poses the robot in the config's postures (a drop-down in the page's panel,
each placed by :meth:`Robot.posture <armswing.robot.robot.Robot.posture>`, soles flat on
z = 0); ``replay --web`` plays a logged run (a time slider and a play button), the floor at
the run's height. ``--screenshot PNG`` opens the page in headless Chromium
(Playwright, imported only then), waits until the browser has drawn the scene, saves a
screenshot and exits instead of serving.


The package's modules, lowest first: :mod:`~armswing.viewer.scene` (the robot's geoms and
markers as viser scene nodes), :mod:`~armswing.viewer.server` (the web server and the
``--port``/``--host``/``--screenshot`` options), :mod:`~armswing.viewer.screenshot`
(headless Chromium) and :mod:`~armswing.viewer.show` (``robot show`` and ``replay --web``).
"""
