"""The hand as data and kinematics, below the simulator: a hand model's spec (`spec`), the models
themselves (`hands`, each with its URDF and README), the paper's hand's anthropometry (`hand`) and
forward kinematics (`kinematics`). Nothing here imports PyBullet."""
