# Simulator node parameters (auv-sim / python -m auv_sim_node). Every value shown is the default;
# `ros2 param describe` (or the README) gives each one's meaning, unit and range.
# The spiral-dive mission of the paper uses neutral ballast (W = B), with which the constant
# propeller thrust X_prop = 3.86 N gives the paper's 1.54 m/s cruise (sqrt(3.86 / 1.62) m/s).
/**:
  ros__parameters:
    time_mode: lockstep
    tick_period: 0.05
    end_time: 300.0
    ballast: neutral
    initial: cruise
