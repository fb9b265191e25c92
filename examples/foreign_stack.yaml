# The spiral dive with a foreign heading controller (examples/foreign_heading_controller.py: an
# ordinary rclpy node with a sim-time timer that never echoes stamps) in place of the project's.
# The simulator runs in paced mode: each tick waits for any rudder command received after it
# (held after pace_timeout), so the foreign node drives it without knowing the lockstep protocol.
#   python -m auv_launch examples/foreign_stack.yaml --run-dir runs/foreign [--domain-id 42]
name: foreign_stack
description: REMUS-100 spiral dive, paced simulator, foreign heading controller, project depth SIFOFLC
nodes:
  auv_sim:
    class: auv_sim_node.ros.node:SimNode
    param_files: [pkg://auv_sim_node/params/sim.yaml]
    parameters:
      time_mode: paced
      exit_on_finish: true
      min_subscribers: 4 # guidance, foreign heading, depth (odom_ned) + recorder (odom_ned)
    ends_graph: true
  guidance:
    class: guidance_node.ros.node:GuidanceNode
    param_files: [pkg://guidance_node/params/guidance.yaml]
  heading_controller:
    cmd: ["${python}", "${graph_dir}/foreign_heading_controller.py"]
    parameters:
      use_sim_time: true
  depth_controller:
    class: auv_control_node.ros.node:DepthControllerNode
    module: auv_control_node
    args: [depth]
    param_files: [pkg://auv_control_node/params/sifoflc_cascade.yaml]
  recorder:
    class: auv_bag.ros.recorder_node:RecorderNode
    module: auv_bag
    parameters:
      output: ${run_dir}/foreign_stack.mcap
      topics: [odom_ned, fins/state, fins/rudder_cmd, fins/stern_cmd, guidance/reference, sim/status]
    drains: true
