# Two REMUS-100 vehicles in one world: one simulator hosts both (one /clock, one tick for both),
# each vehicle flown by its own guidance and SIFOFLC heading and depth controllers in its
# namespace (/remus1, /remus2), the two spirals 20 m apart (remus2 starts 20 m east), both
# recorded in one bag by one recorder. Run it with
#   python -m auv_launch auv_launch/graphs/two_spirals.yaml --run-dir runs/pair [--mode composed] \
#       [-p auv_sim.end_time:=60.0] [--live [PORT]]
# (--live: both vehicles in Foxglove, each in its own frames: docs/live_view.md)
# and score one vehicle of the bag with
#   python -m auv_score runs/pair/two_spirals.mcap --namespace /remus2
# Schema: auv_launch/description.py (namespace: pushes the node into a namespace).
name: two_spirals
description: two REMUS-100 spiral dives in one world, one simulator and clock, one bag
nodes:
  auv_sim:
    class: auv_sim_node.ros.node:SimNode
    module: auv_sim_node
    param_files: [pkg://auv_sim_node/params/sim.yaml]
    parameters:
      exit_on_finish: true
      min_subscribers: 10 # per vehicle guidance, heading, depth (odom_ned) + recorder (odom, odom_ned)
      wait_recorder: true
      vehicles: [remus1, remus2]
      remus1.rudder_source: /remus1/heading1
      remus1.stern_source: /remus1/depth1
      remus2.rudder_source: /remus2/heading2
      remus2.stern_source: /remus2/depth2
      remus2.initial_position: [0.0, 20.0, 0.0] # north, east, depth [m]
    ends_graph: true
  guidance1:
    class: guidance_node.ros.node:GuidanceNode
    module: guidance_node
    namespace: /remus1
    param_files: [pkg://guidance_node/params/guidance.yaml]
  heading1:
    class: auv_control_node.ros.node:HeadingControllerNode
    module: auv_control_node
    namespace: /remus1
    args: [heading]
    param_files: [pkg://auv_control_node/params/sifoflc_cascade.yaml]
  depth1:
    class: auv_control_node.ros.node:DepthControllerNode
    module: auv_control_node
    namespace: /remus1
    args: [depth]
    param_files: [pkg://auv_control_node/params/sifoflc_cascade.yaml]
  guidance2:
    class: guidance_node.ros.node:GuidanceNode
    module: guidance_node
    namespace: /remus2
    param_files: [pkg://guidance_node/params/guidance.yaml]
  heading2:
    class: auv_control_node.ros.node:HeadingControllerNode
    module: auv_control_node
    namespace: /remus2
    args: [heading]
    param_files: [pkg://auv_control_node/params/sifoflc_cascade.yaml]
  depth2:
    class: auv_control_node.ros.node:DepthControllerNode
    module: auv_control_node
    namespace: /remus2
    args: [depth]
    param_files: [pkg://auv_control_node/params/sifoflc_cascade.yaml]
  recorder:
    class: auv_bag.ros.recorder_node:RecorderNode
    module: auv_bag
    parameters:
      output: ${run_dir}/two_spirals.mcap
      topics: [/clock, /tf, /tf_static, sim/status,
               /remus1/odom, /remus1/odom_ned, /remus1/fins/state, /remus1/fins/rudder_cmd,
               /remus1/fins/stern_cmd, /remus1/guidance/reference, /remus1/sim/status,
               /remus2/odom, /remus2/odom_ned, /remus2/fins/state, /remus2/fins/rudder_cmd,
               /remus2/fins/stern_cmd, /remus2/guidance/reference, /remus2/sim/status]
    drains: true
