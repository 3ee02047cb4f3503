"""Physics validation of planned grasps in MuJoCo (the only package that imports
``mujoco``): ``model`` builds a grasp's MuJoCo model, ``replay`` closes the hand and
applies the disturbances, ``validate`` gives each grasp its ``PhysicsResult``."""
